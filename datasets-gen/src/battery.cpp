// QuadStack datasets — battery: a Li-ion cell stack with particle electrodes.
//
// Look-alike of the paper's Battery (§7.2, Table 1; X-ray tomography of a porous
// transition-metal-oxide electrode, Ebner et al. 2013): bottom-up a copper current
// collector, an anode of flat graphite flakes, a separator, a cathode of round oxide
// particles, an aluminium collector. The electrodes are packed particles (many small
// blobs, the hard case for QuadStack): particles sit one per cell of a jittered
// lattice with random radii and overlap; a voxel covered by several belongs to the one
// whose normalised distance is smallest, which gives the flat contacts of sintered
// grains. Each particle has one of 29 grey levels; small carbon-binder blobs fill
// part of the pores.
#include <array>

#include "model.h"
#include "noise.h"

namespace qs::gen::detail {

namespace {

constexpr uint16_t kPore = 0, kCopper = 1, kAluminium = 2, kSeparator = 3, kBinder = 4, kFirstParticle = 5;
constexpr uint32_t kParticleLevels = 29;

// Particles of one electrode: a lattice of cells, one particle per occupied cell.
struct Packing {
    double cellX, cellY, cellZ;     // cell size (model voxels)
    double z0;                      // model height of the lattice origin
    uint32_t layers;                // number of cell layers in z
    double rxMin, rxMax, rzMin, rzMax;  // radii in x/y and in z (model voxels)
    double occupancy;               // fraction of cells holding a particle
    uint64_t salt;
};

struct Particle {
    double cx, cy, cz, rx, rz;
    uint16_t value;
};

// Per column: the voxel tops of the copper collector, anode, separator and cathode.
using LayerTops = std::array<uint16_t, 4>;

class BatteryModel final : public ColumnParamModel<LayerTops> {
public:
    explicit BatteryModel(const Frame& f) : ColumnParamModel(f) {
        // Anode: graphite flakes, wide and flat. Cathode: round oxide particles.
        mPackings[0] = {14, 14, 9, 6, 10, 6.0, 9.5, 3.6, 5.4, 0.93, 11};
        mPackings[1] = {11.5, 11.5, 11.5, 108, 9, 4.2, 7.4, 4.2, 7.4, 0.95, 12};
        mBinder = {6, 6, 6, 6, 34, 1.1, 2.1, 1.1, 2.1, 0.45, 13};
    }

    LayerTops params(double mx, double my) const override {
        const uint64_t s = frame().seed;
        const double copper = 7 + 0.8 * fbm2(salt(s, 1), mx, my, 60, 2);
        const double sepBase = 98 + 3.0 * fbm2(salt(s, 2), mx, my, 140, 3);
        const double sepTop = sepBase + 12 + 1.5 * fbm2(salt(s, 3), mx, my, 90, 2);
        const double alBase = 202 + 0.8 * fbm2(salt(s, 4), mx, my, 60, 2);
        return {uint16_t(frame().voxelsBelow(copper)), uint16_t(frame().voxelsBelow(sepBase)),
                uint16_t(frame().voxelsBelow(sepTop)), uint16_t(frame().voxelsBelow(alBase))};
    }

    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override {
        const uint32_t w = frame().dims.w;
        // Layers, and which electrode (1, 2) each voxel is in (0: none).
        std::vector<uint8_t> region(size_t(nz) * w);
        for (uint32_t x = 0; x < w; ++x) {
            const LayerTops& b = paramsAt(x, y);
            for (uint32_t k = 0; k < nz; ++k) {
                const uint32_t z = z0 + k;
                uint16_t v;
                uint8_t r = 0;
                if (z < b[0]) v = kCopper;
                else if (z < b[1]) v = kPore, r = 1;
                else if (z < b[2]) v = kSeparator;
                else if (z < b[3]) v = kPore, r = 2;
                else v = kAluminium;
                out[size_t(k) * w + x] = v;
                region[size_t(k) * w + x] = r;
            }
        }
        std::vector<double> best(size_t(nz) * w, 1.0);
        for (uint8_t e = 0; e < 2; ++e) paint(mPackings[e], uint8_t(e + 1), y, z0, nz, region, best, out, false);
        // Binder blobs only where no particle is.
        std::fill(best.begin(), best.end(), 1.0);
        for (uint8_t e = 0; e < 2; ++e) paint(mBinder, uint8_t(e + 1), y, z0, nz, region, best, out, true);
    }

private:
    Particle particle(const Packing& p, int64_t i, int64_t j, int64_t l, bool& present) const {
        const uint64_t h = hash3(salt(frame().seed, p.salt), i, j, l);
        present = unit(mix64(h)) < p.occupancy;
        Particle q;
        q.cx = (double(i) + uniform(mix64(h + 1), 0.15, 0.85)) * p.cellX;
        q.cy = (double(j) + uniform(mix64(h + 2), 0.15, 0.85)) * p.cellY;
        q.cz = p.z0 + (double(l) + uniform(mix64(h + 3), 0.15, 0.85)) * p.cellZ;
        const double size = unit(mix64(h + 4));  // one draw: big particles are big in every axis
        q.rx = lerp(p.rxMin, p.rxMax, size);
        q.rz = lerp(p.rzMin, p.rzMax, size);
        q.value = uint16_t(kFirstParticle + (mix64(h + 5) % kParticleLevels));
        return q;
    }

    // Paints the particles of packing p that reach row y into the voxels of `electrode`.
    // Binder blobs fill only pore voxels; particles take a voxel from any particle
    // farther (in normalised distance) than themselves.
    void paint(const Packing& p, uint8_t electrode, uint32_t y, uint32_t z0, uint32_t nz,
               const std::vector<uint8_t>& region, std::vector<double>& best, uint16_t* out, bool binder) const {
        const Frame& f = frame();
        const uint32_t w = f.dims.w;
        const double my = f.my(y);
        const double zlo = f.mz(z0) - p.rzMax, zhi = f.mz(z0 + nz - 1) + p.rzMax;
        const int64_t j0 = floorToInt((my - p.rxMax) / p.cellY), j1 = floorToInt((my + p.rxMax) / p.cellY);
        const int64_t l0 = std::max<int64_t>(0, floorToInt((zlo - p.z0) / p.cellZ));
        const int64_t l1 = std::min<int64_t>(int64_t(p.layers) - 1, floorToInt((zhi - p.z0) / p.cellZ));
        const int64_t i1 = floorToInt((double(w) * f.sx + p.rxMax) / p.cellX);
        for (int64_t j = j0; j <= j1; ++j)
            for (int64_t l = l0; l <= l1; ++l)
                for (int64_t i = floorToInt(-p.rxMax / p.cellX); i <= i1; ++i) {
                    bool present;
                    const Particle q = particle(p, i, j, l, present);
                    if (!present) continue;
                    const double dy = (my - q.cy) / q.rx, remY = 1 - dy * dy;
                    if (remY <= 0) continue;
                    const double hz = q.rz * safeSqrt(remY);
                    const int64_t za = std::max<int64_t>(z0, floorToInt((q.cz - hz) / f.sz - 0.5));
                    const int64_t zb = std::min<int64_t>(int64_t(z0) + nz - 1, floorToInt((q.cz + hz) / f.sz + 0.5));
                    for (int64_t z = za; z <= zb; ++z) {
                        const double dz = (f.mz(uint32_t(z)) - q.cz) / q.rz, remZ = remY - dz * dz;
                        if (remZ <= 0) continue;
                        const double hx = q.rx * safeSqrt(remZ);
                        const int64_t xa = std::max<int64_t>(0, floorToInt((q.cx - hx) / f.sx - 0.5));
                        const int64_t xb = std::min<int64_t>(int64_t(w) - 1, floorToInt((q.cx + hx) / f.sx + 0.5));
                        const size_t base = size_t(z - z0) * w;
                        for (int64_t x = xa; x <= xb; ++x) {
                            const size_t at = base + size_t(x);
                            if (region[at] != electrode) continue;
                            if (binder && out[at] != kPore) continue;
                            const double dx = (f.mx(uint32_t(x)) - q.cx) / q.rx;
                            const double d2 = dx * dx + dy * dy + dz * dz;
                            if (d2 < best[at]) {
                                best[at] = d2;
                                out[at] = binder ? kBinder : q.value;
                            }
                        }
                    }
                }
    }

    std::array<Packing, 2> mPackings;
    Packing mBinder;
};

}  // namespace

void addBatteryFamily(std::vector<FamilyDef>& out) {
    std::vector<AttributeInfo> a = {attr(kPore, "pore (electrolyte)", 20, 20, 30, 0),
                                    attr(kCopper, "copper collector", 200, 110, 50),
                                    attr(kAluminium, "aluminium collector", 190, 190, 200),
                                    attr(kSeparator, "separator", 240, 240, 230),
                                    attr(kBinder, "carbon binder", 70, 70, 80)};
    for (uint32_t k = 0; k < kParticleLevels; ++k) {
        const uint8_t g = uint8_t(90 + k * 5);
        a.push_back(attr(kFirstParticle + k, ("particle grey " + std::to_string(k)).c_str(), g, uint8_t(g * 9 / 10),
                         uint8_t(g * 7 / 10)));
    }
    FamilyInfo i = makeInfo("battery",
                            "Battery look-alike: current collectors and a separator between two electrodes of "
                            "packed particles (many small blobs), 34 values",
                            {512, 512, 210}, kFirstParticle + kParticleLevels, std::move(a), 0.5, 0.3);
    i.voxelSize = {0.37e-6, 0.37e-6, 0.37e-6};
    out.push_back({std::move(i), factory<BatteryModel>()});
}

}  // namespace qs::gen::detail
