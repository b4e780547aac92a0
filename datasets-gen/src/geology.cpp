// QuadStack datasets — geological families: strata, terrain1, terrain2.
//
// Look-alikes of the paper's Terrain 1 and Terrain 2 (§7.2, Table 1: voxel models of
// the Dutch subsurface, DGM/GeoTOP, Gunnink et al. 2013) and of the 10-layer volume
// of its Fig. 1. A column is built as geology is: a lower group of units deposited with
// varying thickness (zero where a unit pinches out), folded, cut by normal faults, then
// eroded down to an unconformity; an upper group onlapping that surface; channels and
// lenses cut and filled; last, air above an eroded topographic surface. Everything is
// a function of (x, y) in model units, so each column is a short list of runs.
#include <array>

#include "model.h"
#include "noise.h"

namespace qs::gen::detail {

namespace {

constexpr uint16_t kAir = 0;

// One unit: nominal thickness (model voxels), relative variation of the thickness
// (noise at `wavelength`), and `pinch` (fraction of the thickness taken away
// everywhere: where the noise is low the unit thins to zero).
struct UnitSpec {
    uint16_t value;
    double thickness, variation, wavelength, pinch;
};

struct FaultSpec {
    double px, py;       // a point of the trace (fractions of the model's w and h)
    double nx, ny;       // unit normal of the trace; the hanging wall is on the -n side
    double slope;        // tan(dip): the plane rises `slope` per model voxel along +n
    double throwZ;       // vertical throw (model voxels)
    double bend;         // amplitude (model voxels) of the trace's waviness
    bool young;          // younger than the unconformity: also offsets the upper group
};

// A sinuous channel along x: centre y = cy + amp · sin(x / wavelength + phase) + noise,
// parabolic cross-section of half-width `half` and depth `depth` below `top`.
struct ChannelSpec {
    double cy, amp, wavelength, phase, half, depth, top;
    uint16_t fill, plug;   // sand fill, and the clay plug of its upper part (plug == fill: none)
    double plugFraction;   // top fraction of the depth filled by the plug
};

// A biconvex lens: centre (cx, cy), radii (rx, ry), maximum thickness, centred at
// `offset` above the unconformity surface.
struct LensSpec {
    double cx, cy, rx, ry, thickness, offset;
    uint16_t value;
};

struct TopoSpec {
    double base, relief, wavelength;
    int octaves;
    double valleyY, valleyAmp, valleyWavelength, valleyDepth, valleyHalf;
};

struct GeoSpec {
    double lowerBase, lowerBaseRelief;
    std::vector<UnitSpec> lower;
    double foldAmp, foldWavelength, foldNx, foldNy;  // main fold train
    double domeAmp, domeWavelength;                  // cross folds (dome and basin)
    double dipX;                                     // regional dip (model voxels per voxel)
    std::vector<FaultSpec> faults;
    bool unconformity;
    double uncBase, uncRelief, uncWavelength;
    double upperBase;
    std::vector<UnitSpec> upper;
    // Channel belt (terrain2): a sinuous band whose base cuts down into older units,
    // filled with belt deposits and, inside, stacked channels.
    bool belt;
    double beltY, beltAmp, beltWavelength, beltHalf, beltTop, beltDepth;
    uint16_t beltFill;
    std::vector<ChannelSpec> channels;
    std::vector<LensSpec> lenses;
    TopoSpec topo;
};

// Thickness of a unit at (x, y).
double thickness(const UnitSpec& u, uint64_t seed, double x, double y) {
    const double n = fbm2(salt(seed, 100 + u.value), x, y, u.wavelength, 3);
    const double t = u.thickness * (1 + u.variation * n - u.pinch);
    return t > 0 ? t : 0;
}

class GeoModel final : public ColumnRunModel {
public:
    GeoModel(const Frame& f, GeoSpec spec, const Dims& model) : ColumnRunModel(f), mSpec(std::move(spec)), mModel(model) {}

protected:
    void column(uint32_t xi, uint32_t yi, Profile& out, Profile& work) const override {
        const GeoSpec& s = mSpec;
        const uint64_t seed = frame().seed;
        const double x = frame().mx(xi), y = frame().my(yi);
        const double W = mModel.w, H = mModel.h;

        // Lower group: units stacked from a wavy base; the last one extends upwards.
        double z = s.lowerBase + s.lowerBaseRelief * fbm2(salt(seed, 1), x, y, 300, 3);
        z += s.dipX * (x - 0.5 * W);
        double deform = 0;
        if (s.foldAmp != 0) {
            const double warp = 0.15 * fbm2(salt(seed, 2), x, y, s.foldWavelength, 2);
            deform += s.foldAmp * sinTurns((x * s.foldNx + y * s.foldNy) / s.foldWavelength + warp + unit(salt(seed, 3)));
        }
        if (s.domeAmp != 0)
            deform += s.domeAmp * sinTurns(x / s.domeWavelength + unit(salt(seed, 4))) *
                      cosTurns(y / s.domeWavelength + unit(salt(seed, 5)));
        out.clear();
        for (size_t i = 0; i < s.lower.size(); ++i) {
            const UnitSpec& u = s.lower[i];
            z += thickness(u, seed, x, y);
            out.emit(i + 1 == s.lower.size() ? Profile::kTop : z + deform, u.value);
        }

        // Old faults offset the lower group only; the unconformity seals them.
        for (const FaultSpec& f : s.faults)
            if (!f.young) applyFault(f, x, y, out);

        if (s.unconformity) {
            const double uz = unconformity(x, y);
            work.clear();
            double top = uz;
            double level = s.upperBase;
            for (size_t i = 0; i < s.upper.size(); ++i) {
                const UnitSpec& u = s.upper[i];
                level += thickness(u, seed, x, y);
                top = std::max(top, level);  // onlap: a unit fills the lows of the surface first
                work.emit(i + 1 == s.upper.size() ? Profile::kTop : top, u.value);
            }
            out.spliceAbove(uz, work);
        }
        for (const FaultSpec& f : s.faults)
            if (f.young) applyFault(f, x, y, out);

        if (s.belt) paintBelt(x, y, out);
        for (size_t i = 0; i < s.channels.size(); ++i) paintChannel(s.channels[i], i, x, y, out);
        if (!s.lenses.empty()) {
            const double uz = s.unconformity ? unconformity(x, y) : 0;
            for (const LensSpec& l : s.lenses) {
                const double dx = (x - l.cx) / l.rx, dy = (y - l.cy) / l.ry, q = dx * dx + dy * dy;
                if (q >= 1) continue;
                const double half = 0.5 * l.thickness * (1 - q);
                out.paint(uz + l.offset - half, uz + l.offset + half, l.value);
            }
        }

        // Eroded topography: fractal relief with ridges, a river valley cut into it.
        const TopoSpec& t = s.topo;
        const double n = fbm2(salt(seed, 6), x, y, t.wavelength, t.octaves);
        const double r = 1 - 2 * std::abs(fbm2(salt(seed, 7), x, y, 0.7 * t.wavelength, 3));
        double surface = t.base + t.relief * (0.7 * n + 0.3 * r);
        if (t.valleyDepth > 0) {
            // A meandering valley: a sine train made irregular by noise of the same scale.
            const double cy = t.valleyY * H + 0.5 * t.valleyAmp * sinTurns(x / t.valleyWavelength + unit(salt(seed, 8))) +
                              t.valleyAmp * fbm2(salt(seed, 9), x, 0, t.valleyWavelength, 2);
            const double d = std::abs(y - cy) / t.valleyHalf;
            surface -= t.valleyDepth * (1 - smoothstep(d));
        }
        out.paint(surface, Profile::kTop, kAir);
    }

private:
    double unconformity(double x, double y) const {
        const uint64_t seed = frame().seed;
        const GeoSpec& s = mSpec;
        return s.uncBase + s.uncRelief * fbm2(salt(seed, 10), x, y, s.uncWavelength, 4);
    }

    void applyFault(const FaultSpec& f, double x, double y, Profile& p) const {
        const uint64_t seed = frame().seed;
        const size_t k = size_t(&f - mSpec.faults.data());
        const double sd = (x - f.px * mModel.w) * f.nx + (y - f.py * mModel.h) * f.ny +
                          f.bend * fbm2(salt(seed, 20 + k), x, y, 250, 2);
        const double zf = 0.5 * mModel.d + f.slope * sd;
        p.fault(zf, f.throwZ);
    }

    void paintBelt(double x, double y, Profile& p) const {
        const GeoSpec& s = mSpec;
        const uint64_t seed = frame().seed;
        const double cy = s.beltY * mModel.h + s.beltAmp * sinTurns(x / s.beltWavelength + unit(salt(seed, 30)));
        const double d = (y - cy) / s.beltHalf;
        if (d * d >= 1) return;
        const double top = s.beltTop + 3 * fbm2(salt(seed, 31), x, y, 200, 2);
        const double base = top - s.beltDepth * (1 - d * d * d * d) * (0.8 + 0.2 * fbm2(salt(seed, 32), x, y, 120, 2));
        p.paint(base, top, s.beltFill);
    }

    void paintChannel(const ChannelSpec& c, size_t k, double x, double y, Profile& p) const {
        const uint64_t seed = frame().seed;
        double cy = c.cy * mModel.h + c.amp * sinTurns(x / c.wavelength + c.phase) +
                    0.25 * c.amp * fbm2(salt(seed, 40 + k), x, 0, c.wavelength, 2);
        if (mSpec.belt) cy += mSpec.beltAmp * sinTurns(x / mSpec.beltWavelength + unit(salt(seed, 30)));
        const double d = (y - cy) / c.half;
        if (d * d >= 1) return;
        const double top = c.top + 2 * fbm2(salt(seed, 50 + k), x, y, 150, 2);
        const double bottom = top - c.depth * (1 - d * d);
        const double plugBase = top - c.plugFraction * c.depth;
        p.paint(bottom, top, c.fill);
        if (c.plug != c.fill && plugBase > bottom) p.paint(plugBase, top, c.plug);
    }

    GeoSpec mSpec;
    Dims mModel;
};

// Seeded jitter of a spec number: value + (u - 0.5) · range.
double jitter(uint64_t seed, uint64_t k, double value, double range) { return value + (unit(salt(seed, 900 + k)) - 0.5) * range; }

GeoSpec strataSpec(uint64_t seed) {
    GeoSpec s{};
    s.lowerBase = -8, s.lowerBaseRelief = 3;
    s.lower = {{1, 20, 0.30, 160, 0.0}, {2, 12, 0.90, 110, 0.30}, {3, 16, 0.35, 140, 0.0},
               {4, 9, 1.00, 90, 0.35},  {5, 15, 0.40, 150, 0.0},  {6, 40, 0.20, 200, 0.0}};
    s.foldAmp = 11, s.foldWavelength = 300, s.foldNx = 0.92, s.foldNy = 0.39;
    s.dipX = 0.05;
    s.faults = {{jitter(seed, 1, 0.5, 0.2), 0.5, 0.9397, 0.3420, 3.0, 11, 5, true}};
    s.unconformity = true;
    s.uncBase = jitter(seed, 2, 66, 6), s.uncRelief = 7, s.uncWavelength = 150;
    s.upperBase = 56;
    s.upper = {{7, 10, 0.40, 130, 0.0}, {8, 8, 0.60, 100, 0.10}, {9, 12, 0.30, 150, 0.0}, {10, 30, 0.2, 150, 0.0}};
    s.topo = {104, 7, 110, 4, jitter(seed, 3, 0.6, 0.2), 25, 160, 9, 26};
    return s;
}

GeoSpec terrain1Spec(uint64_t seed) {
    GeoSpec s{};
    s.lowerBase = -30, s.lowerBaseRelief = 6;
    s.lower = {{1, 26, 0.30, 260, 0.0}, {2, 18, 0.80, 180, 0.25}, {3, 22, 0.40, 220, 0.0},
               {4, 12, 1.00, 140, 0.35}, {5, 24, 0.35, 240, 0.0}, {6, 14, 0.90, 160, 0.30},
               {7, 20, 0.40, 200, 0.0},  {8, 60, 0.20, 300, 0.0}};
    s.foldAmp = 40, s.foldWavelength = 640, s.foldNx = 0.92, s.foldNy = 0.39;
    s.dipX = 0.03;
    s.domeAmp = 9, s.domeWavelength = 340;
    s.faults = {{jitter(seed, 1, 0.33, 0.1), 0.5, 0.9, 0.4359, 2.5, 24, 12, false},
                {jitter(seed, 2, 0.68, 0.1), 0.5, -0.7071, 0.7071, 3.0, 15, 10, true}};
    s.unconformity = true;
    s.uncBase = jitter(seed, 3, 122, 8), s.uncRelief = 16, s.uncWavelength = 320;
    s.upperBase = 100;
    s.upper = {{9, 18, 0.40, 240, 0.0}, {10, 20, 0.70, 200, 0.15}, {11, 16, 0.40, 260, 0.0}, {12, 50, 0.2, 300, 0.0}};
    s.channels = {{jitter(seed, 4, 0.32, 0.1), 55, 330, unit(salt(seed, 5)), 22, 14, 176, 13, 13, 0},
                  {jitter(seed, 6, 0.72, 0.1), 40, 260, unit(salt(seed, 7)), 18, 11, 164, 13, 13, 0}};
    for (uint64_t i = 0; i < 6; ++i) {
        const uint64_t h = salt(seed, 60 + i);
        s.lenses.push_back({uniform(mix64(h), 80, 944), uniform(mix64(h + 1), 60, 452), uniform(mix64(h + 2), 40, 90),
                            uniform(mix64(h + 3), 25, 60), uniform(mix64(h + 4), 6, 10), uniform(mix64(h + 5), -45, 30),
                            14});
    }
    s.topo = {204, 14, 260, 5, jitter(seed, 8, 0.45, 0.2), 50, 420, 26, 60};
    return s;
}

GeoSpec terrain2Spec(uint64_t seed) {
    GeoSpec s{};
    s.lowerBase = -15, s.lowerBaseRelief = 4;
    s.lower = {{1, 45, 0.20, 300, 0.0}, {2, 35, 0.35, 260, 0.0}, {3, 22, 0.80, 200, 0.25},
               {4, 40, 0.25, 300, 0.0}, {5, 30, 0.40, 240, 0.0}, {6, 28, 0.60, 220, 0.10},
               {7, 36, 0.30, 280, 0.0}, {8, 42, 0.25, 300, 0.0}, {9, 80, 0.15, 300, 0.0}};
    s.dipX = 0.02;
    s.belt = true;
    s.beltY = jitter(seed, 1, 0.5, 0.15), s.beltAmp = 60, s.beltWavelength = 520, s.beltHalf = 95;
    s.beltTop = 262, s.beltDepth = 58, s.beltFill = 12;
    for (uint64_t i = 0; i < 4; ++i) {
        const uint64_t h = salt(seed, 70 + i);
        const bool plugged = (mix64(h) & 3) != 0;
        s.channels.push_back({s.beltY + uniform(mix64(h + 1), -0.06, 0.06), uniform(mix64(h + 2), 25, 45),
                              uniform(mix64(h + 3), 140, 220), unit(mix64(h + 4)), uniform(mix64(h + 5), 16, 24),
                              uniform(mix64(h + 6), 14, 20), 222 + 10.0 * double(i), 10, uint16_t(plugged ? 11 : 10), 0.4});
    }
    s.topo = {342, 5, 220, 4, jitter(seed, 2, 0.3, 0.2), 30, 380, 8, 28};
    return s;
}

}  // namespace

void addGeologyFamilies(std::vector<FamilyDef>& out) {
    // Air is value 0 and nodata; x and y are 25 or 100 m, z 0.5 m (GeoTOP/DGM-like cells).
    auto add = [&](FamilyInfo info, double cell, GeoSpec (*spec)(uint64_t)) {
        info.nodata = 0;
        info.voxelSize = {cell, cell, 0.5};
        const Dims model = info.dims;
        out.push_back({std::move(info), [spec, model](const Frame& f) -> std::unique_ptr<Model> {
                           return std::make_unique<GeoModel>(f, spec(f.seed), model);
                       }});
    };
    add(makeInfo("strata",
                 "default 10-unit geological volume: folded strata, a normal fault, pinch-outs, an unconformity, "
                 "air above an eroded surface",
                 {256, 256, 128}, 11,
                 {attr(0, "air", 200, 225, 255, 0), attr(1, "basement claystone", 96, 72, 64),
                  attr(2, "sandstone", 214, 178, 96), attr(3, "siltstone", 150, 128, 96), attr(4, "coal", 48, 40, 40),
                  attr(5, "limestone", 170, 190, 200), attr(6, "marl", 140, 160, 120),
                  attr(7, "basal gravel", 200, 150, 110), attr(8, "glauconitic sand", 110, 150, 90),
                  attr(9, "clay", 120, 110, 150), attr(10, "loess", 230, 205, 140)},
                 0.5, 0.45),
        25, strataSpec);
    add(makeInfo("terrain1",
                 "Terrain 1 look-alike: folded and faulted strata, pinch-outs, an erosional unconformity, "
                 "channels and lenses, air above eroded topography",
                 {1024, 512, 250}, 15,
                 {attr(0, "air", 200, 225, 255, 0), attr(1, "chalk", 236, 236, 220), attr(2, "marl", 150, 170, 120),
                  attr(3, "claystone", 110, 90, 80), attr(4, "lignite", 60, 45, 40),
                  attr(5, "fine sandstone", 210, 180, 110), attr(6, "shale", 90, 100, 110),
                  attr(7, "sandstone", 200, 150, 80), attr(8, "silty clay", 140, 120, 150),
                  attr(9, "basal gravel", 190, 140, 100), attr(10, "marine clay", 100, 140, 160),
                  attr(11, "fluvial sand", 230, 200, 120), attr(12, "loam", 180, 150, 110),
                  attr(13, "channel sand", 250, 220, 60), attr(14, "peat lens", 80, 55, 30)},
                 0.5, 0.38),
        100, terrain1Spec);
    add(makeInfo("terrain2",
                 "Terrain 2 look-alike: gently dipping units with pinch-outs, a buried channel belt cutting "
                 "across them, air above low-relief topography",
                 {512, 512, 400}, 13,
                 {attr(0, "air", 200, 225, 255, 0), attr(1, "marine clay", 90, 110, 130),
                  attr(2, "shell sand", 220, 210, 170), attr(3, "glauconitic clay", 90, 130, 90),
                  attr(4, "fine sand", 230, 200, 130), attr(5, "silt", 170, 150, 120),
                  attr(6, "estuarine clay", 120, 120, 150), attr(7, "medium sand", 240, 180, 90),
                  attr(8, "loam", 180, 140, 100), attr(9, "Holocene clay and peat", 110, 90, 70),
                  attr(10, "channel sand", 250, 220, 60), attr(11, "clay plug", 70, 90, 80),
                  attr(12, "point-bar sand", 230, 160, 60)},
                 0.5, 0.6),
        100, terrain2Spec);
}

}  // namespace qs::gen::detail
