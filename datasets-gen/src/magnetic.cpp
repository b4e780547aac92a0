// QuadStack datasets — magnetic: a quantised field of a reconnecting current sheet pair.
//
// Look-alike of the paper's Magnetic (§7.2, Table 1; a snapshot of a relativistic
// magnetic reconnection simulation, Guo et al. 2014): the in-plane field component of a
// double Harris sheet, B = tanh((z - z1)/δ1) - tanh((z - z2)/δ2) - 1, which is ±1 away
// from two thin current sheets and flips sign across each. The sheets are kinked
// (their height varies over x, y), thicken into chains of plasmoids (magnetic islands)
// along x, and a weak 3D turbulence rides on top. The field is quantised to 32 levels.
#include <array>

#include "model.h"
#include "noise.h"

namespace qs::gen::detail {

namespace {

constexpr uint32_t kLevels = 32;

// Per column: height and half-thickness of both sheets (model voxels).
using SheetParams = std::array<float, 4>;

class MagneticModel final : public ColumnParamModel<SheetParams> {
public:
    explicit MagneticModel(const Frame& f) : ColumnParamModel(f) {}

    SheetParams params(double mx, double my) const override {
        SheetParams p;
        for (int k = 0; k < 2; ++k) {
            const uint64_t ks = salt(frame().seed, uint64_t(10 * k));
            const double centre = (k == 0 ? 128 : 384) + 14 * fbm2(salt(ks, 1), mx, my, 260, 3);
            // Plasmoid chain: islands along x whose phase drifts slowly with y.
            const double phase = 0.35 * fbm2(salt(ks, 2), 0, my, 300, 2) + unit(salt(ks, 3));
            const double island = sinTurns(mx / 128 + phase);
            const double bulge = island > 0 ? island * island : 0;
            const double thick = 1.1 * (1 + 18 * bulge * (0.6 + 0.4 * fbm2(salt(ks, 4), mx, my, 150, 2)));
            p[size_t(2 * k)] = float(centre);
            p[size_t(2 * k + 1)] = float(thick > 0.8 ? thick : 0.8);
        }
        return p;
    }

    void fillRow(uint32_t y, uint32_t z0, uint32_t nz, uint16_t* out) const override {
        const Frame& f = frame();
        const uint32_t w = f.dims.w;
        const uint64_t turb = salt(f.seed, 99);
        const double my = f.my(y);
        for (uint32_t x = 0; x < w; ++x) {
            const SheetParams& c = paramsAt(x, y);
            const double mx = f.mx(x);
            const double z1 = c[0], d1 = c[1], z2 = c[2], d2 = c[3];
            for (uint32_t k = 0; k < nz; ++k) {
                const double mz = f.mz(z0 + k);
                const double b0 = softTanh((mz - z1) / d1) - softTanh((mz - z2) / d2) - 1;
                // Turbulence lives near the sheets; the lobes far from them are quiet, and
                // their saturated field (±1) sits inside the end levels: there the noise
                // (|noise3| < 2, times 0.01) cannot change the level, so it is skipped.
                if (b0 == 1 || b0 == -1) {
                    out[size_t(k) * w + x] = uint16_t(b0 > 0 ? kLevels - 1 : 0);
                    continue;
                }
                const double b = b0 + (0.01 + 0.08 * (1 - b0 * b0)) * noise3(turb, mx / 64, my / 64, mz / 48);
                const double t = std::floor((b + 1) * (kLevels / 2));
                out[size_t(k) * w + x] = uint16_t(t < 0 ? 0 : t >= kLevels ? kLevels - 1 : t);
            }
        }
    }
};

}  // namespace

void addMagneticFamily(std::vector<FamilyDef>& out) {
    std::vector<AttributeInfo> a;
    for (uint32_t k = 0; k < kLevels; ++k) {
        // Diverging blue - white - red over the levels.
        const uint32_t t = k * 255 / (kLevels - 1);
        const uint8_t r = uint8_t(t < 128 ? 40 + t * 215 / 128 : 255);
        const uint8_t g = uint8_t(t < 128 ? 60 + t * 195 / 128 : 255 - (t - 128) * 215 / 127);
        const uint8_t bl = uint8_t(t < 128 ? 255 : 255 - (t - 128) * 215 / 127);
        a.push_back(attr(k, ("B level " + std::to_string(k)).c_str(), r, g, bl));
    }
    out.push_back({makeInfo("magnetic",
                            "Magnetic look-alike: field of a kinked double current sheet with plasmoid chains and "
                            "weak turbulence, quantised to 32 levels",
                            {512, 512, 512}, kLevels, std::move(a), 0, 0.25),
                   factory<MagneticModel>()});
}

}  // namespace qs::gen::detail
