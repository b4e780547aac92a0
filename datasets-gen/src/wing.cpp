// QuadStack datasets — wing: the structure of an aircraft wing box.
//
// Look-alike of the paper's Wing (§7.2, Table 1; a part of a topology-optimised wing,
// Aage et al. 2017): seen from above, x runs along the span (root at x = 0) and y
// along the chord of a swept, tapered wing; z is the thickness direction. Columns
// outside the planform are empty. Inside, bottom-up: the lower skin's plies, the
// interior (void, or foam and honeycomb cores near the leading and trailing edges),
// the upper skin's plies. Vertical members cut through the interior: three spars along
// the span with caps at the skins, ribs across it with flanges and round lightening
// holes, stringers under the skins, doubler plies near the root, an erosion shield on
// the leading edge, and small porosity voids in the cores.
#include <array>

#include "model.h"
#include "noise.h"

namespace qs::gen::detail {

namespace {

enum : uint16_t {
    kOutside = 0, kInterior = 1, kLowerOuter = 2, kLowerInner = 3, kUpperInner = 4, kUpperOuter = 5,
    kFrontSpar = 6, kRearSpar = 7, kCentreSpar = 8, kRib = 9, kStringer = 10, kLeadingCore = 11,
    kTrailingCore = 12, kSparCap = 13, kRibFlange = 14, kErosionShield = 15, kDoubler = 16, kTrailingWedge = 17,
    kPorosity = 18,
};

constexpr double kPly = 2.5;          // ply thickness (model voxels)
constexpr double kRibPitch = 64;      // spanwise distance between ribs
constexpr double kRibHalf = 1.5;      // half-thickness of a rib web
constexpr double kFlangeHalf = 5;     // half-width of a rib flange
constexpr double kSparHalf = 2.5;     // half-thickness of a spar web
constexpr double kCapHalf = 8;        // half-width of a spar cap
constexpr double kCapThick = 3;
constexpr double kFlangeThick = 2;
constexpr double kStringerPitch = 0.055;  // chord fraction between stringers
constexpr double kStringerHalf = 1.6;
constexpr double kStringerHeight = 5;

class WingModel final : public ColumnRunModel {
public:
    explicit WingModel(const Frame& f) : ColumnRunModel(f) {}

protected:
    void column(uint32_t xi, uint32_t yi, Profile& p, Profile&) const override {
        const uint64_t seed = frame().seed;
        const double x = frame().mx(xi), y = frame().my(yi);
        p.reset(kOutside);
        // Planform: swept leading edge, tapered chord.
        const double le = 120 + 0.35 * x, chord = 760 - 0.40 * x;
        const double xi01 = (y - le) / chord;
        if (xi01 <= 0 || xi01 >= 1) return;
        // Airfoil: rounded nose (rational rise), thin trailing edge, flatter bottom.
        const double shape = ((1 - xi01) * xi01 / (xi01 + 0.05)) / 0.64 + 0.03;
        const double half = (70 - 0.03 * x) * shape;
        const double mid = 70 + 0.02 * x + 6 * 4 * xi01 * (1 - xi01);
        const double zl = mid - 0.8 * half, zu = mid + half;
        const double inner = 2 * kPly + (x < 260 ? kPly : 0);  // doubler plies near the root
        const double a = zl + inner, b = zu - inner;           // the interior

        p.paint(zl, zu, kInterior);
        p.paint(zl, zl + kPly, kLowerOuter);
        p.paint(zl + kPly, zl + 2 * kPly, kLowerInner);
        p.paint(zu - 2 * kPly, zu - kPly, kUpperInner);
        p.paint(zu - kPly, zu, kUpperOuter);
        if (x < 260) {
            p.paint(zl + 2 * kPly, a, kDoubler);
            p.paint(b, zu - 2 * kPly, kDoubler);
        }
        if (xi01 < 0.03) p.paint(zl, zu, kErosionShield);
        if (b <= a) return;

        // Cores near the edges, with porosity voids; a solid wedge at the trailing edge.
        if (xi01 < 0.09 || xi01 > 0.84) {
            p.paint(a, b, xi01 < 0.09 ? kLeadingCore : kTrailingCore);
            const double n = fbm2(salt(seed, 1), x, y, 9, 2);
            if (n > 0.55) {
                const double c = 0.5 * (a + b) + 0.3 * (b - a) * fbm2(salt(seed, 2), x, y, 40, 1);
                const double t = (n - 0.55) * 8;
                p.paint(c - t, c + t, kPorosity);
            }
        }
        if (xi01 > 0.95) p.paint(a, b, kTrailingWedge);

        // Stringers under both skins, between the front and rear spars.
        if (xi01 > 0.15 && xi01 < 0.62) {
            const double s = (xi01 - 0.15) / kStringerPitch;
            const double d = (s - std::floor(s + 0.5)) * kStringerPitch * chord;
            if (std::abs(d) < kStringerHalf) {
                p.paint(a, a + kStringerHeight, kStringer);
                p.paint(b - kStringerHeight, b, kStringer);
            }
        }

        // Spars: webs through the interior, caps along the skins.
        const std::array<double, 3> sparAt = {0.15, 0.40, 0.62};
        const std::array<uint16_t, 3> sparValue = {kFrontSpar, kCentreSpar, kRearSpar};
        for (size_t k = 0; k < 3; ++k) {
            if (k == 1 && x > 640) continue;  // the centre spar ends part-way out
            const double d = std::abs(y - (le + sparAt[k] * chord));
            if (d < kCapHalf) {
                p.paint(a, a + kCapThick, kSparCap);
                p.paint(b - kCapThick, b, kSparCap);
            }
            if (d < kSparHalf) p.paint(a, b, sparValue[k]);
        }

        // Ribs: webs across the chord with flanges on the skins and lightening holes.
        const double r = x / kRibPitch, dr = (r - std::floor(r + 0.5)) * kRibPitch;
        if (std::abs(dr) < kFlangeHalf && xi01 > 0.09 && xi01 < 0.84) {
            p.paint(a, a + kFlangeThick, kRibFlange);
            p.paint(b - kFlangeThick, b, kRibFlange);
            if (std::abs(dr) < kRibHalf) {
                p.paint(a, b, kRib);
                // One hole per bay between spars, sized to the bay and the depth.
                const std::array<double, 4> bays = {0.15, 0.40, 0.62, 0.84};
                for (size_t k = 0; k + 1 < bays.size(); ++k) {
                    if (xi01 <= bays[k] || xi01 >= bays[k + 1]) continue;
                    const double yc = le + 0.5 * (bays[k] + bays[k + 1]) * chord;
                    const double rad = std::min(0.32 * (bays[k + 1] - bays[k]) * chord, 0.36 * (b - a));
                    const double dy = y - yc, rem = rad * rad - dy * dy;
                    if (rem > 0) {
                        const double zc = 0.5 * (a + b), hz = safeSqrt(rem);
                        p.paint(zc - hz, zc + hz, kInterior);
                    }
                }
            }
        }
    }
};

}  // namespace

void addWingFamily(std::vector<FamilyDef>& out) {
    FamilyInfo i = makeInfo(
        "wing",
        "Wing look-alike: swept, tapered wing box with ply skins, spars and caps, ribs with lightening holes, "
        "stringers, cores and voids, 19 values",
        {1024, 1024, 163}, 19,
        {attr(kOutside, "outside", 0, 0, 0, 0), attr(kInterior, "interior void", 40, 40, 60, 0),
         attr(kLowerOuter, "lower skin outer ply", 70, 110, 170), attr(kLowerInner, "lower skin inner ply", 100, 140, 200),
         attr(kUpperInner, "upper skin inner ply", 120, 170, 220), attr(kUpperOuter, "upper skin outer ply", 90, 150, 210),
         attr(kFrontSpar, "front spar", 220, 120, 60), attr(kRearSpar, "rear spar", 200, 90, 50),
         attr(kCentreSpar, "centre spar", 230, 150, 80), attr(kRib, "rib", 230, 200, 90),
         attr(kStringer, "stringer", 160, 200, 120), attr(kLeadingCore, "leading-edge foam core", 210, 210, 170),
         attr(kTrailingCore, "trailing-edge honeycomb", 190, 170, 120), attr(kSparCap, "spar cap", 170, 80, 60),
         attr(kRibFlange, "rib flange", 200, 170, 60), attr(kErosionShield, "erosion shield", 220, 220, 230),
         attr(kDoubler, "doubler ply", 60, 90, 140), attr(kTrailingWedge, "trailing-edge wedge", 150, 120, 100),
         attr(kPorosity, "porosity void", 255, 60, 60)},
        0.5, 0.45);
    i.voxelSize = {0.01, 0.01, 0.01};
    out.push_back({std::move(i), factory<WingModel>()});
}

}  // namespace qs::gen::detail
