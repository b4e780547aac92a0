// Layer surfaces from the tree against the SBR of the same volume (the reference: its
// runs are the maximal runs of every column).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

struct SurfaceCase {
    const char* name;
    test::LayeredParams params;
    bool merge = true;
    bool absorb = true;
};

test::LayeredParams layered(Dims dims, uint32_t layers, uint32_t materials, uint64_t seed, AttrType type = AttrType::kU8,
                            bool air = true) {
    test::LayeredParams p;
    p.dims = dims;
    p.layers = layers;
    p.materials = materials;
    p.seed = seed;
    p.type = type;
    p.air = air;
    return p;
}

// Reference extent of `value` from the SBR: per column, the runs of the value.
UnitExtent referenceExtent(const Sbr& sbr, uint32_t value, Occurrence occ) {
    const Dims& d = sbr.dims();
    UnitExtent ref;
    ref.width = d.w, ref.height = d.h;
    ref.bottom.assign(d.columns(), 0);
    ref.top.assign(d.columns(), 0);
    ref.runs.assign(d.columns(), 0);
    for (uint64_t c = 0; c < d.columns(); ++c) {
        auto attrs = sbr.attrs(c);
        auto tops = sbr.tops(c);
        std::vector<std::pair<uint32_t, uint32_t>> runs;
        for (size_t k = 0; k < attrs.size(); ++k)
            if (attrs[k] == value) runs.push_back({k ? tops[k - 1] : 0u, tops[k]});
        ref.runs[c] = uint32_t(runs.size());
        if (runs.empty()) continue;
        const auto lo = runs.front(), hi = runs.back();
        switch (occ) {
            case Occurrence::kEnvelope: ref.bottom[c] = lo.first, ref.top[c] = hi.second; break;
            case Occurrence::kUppermost: ref.bottom[c] = hi.first, ref.top[c] = hi.second; break;
            case Occurrence::kLowermost: ref.bottom[c] = lo.first, ref.top[c] = lo.second; break;
        }
    }
    return ref;
}

// A grid against the reference: present exactly where the unit is, z(column) there.
template <typename Z>
void expectGrid(const SurfaceGrid& grid, const UnitExtent& want, Z&& z) {
    ASSERT_EQ(grid.width, want.width);
    ASSERT_EQ(grid.height, want.height);
    for (uint32_t y = 0; y < want.height; ++y)
        for (uint32_t x = 0; x < want.width; ++x) {
            const uint64_t c = want.index(x, y);
            ASSERT_EQ(grid.present(x, y), want.runs[c] != 0) << x << " " << y;
            if (!want.runs[c]) continue;
            ASSERT_DOUBLE_EQ(grid.at(x, y), z(c)) << x << " " << y;
        }
}

class SurfaceTest : public ::testing::TestWithParam<SurfaceCase> {};

TEST_P(SurfaceTest, EqualsSbrRunsForEveryValueAndOccurrence) {
    const SurfaceCase& tc = GetParam();
    Volume v = test::makeLayered(tc.params);
    Sbr sbr = buildSbr(v.view()).value();
    BuildOptions bo;
    bo.merge = tc.merge;
    bo.absorbPinchOuts = tc.absorb;
    QuadStack q = buildQuadStack(sbr, bo).value();
    ASSERT_TRUE(validateInvariant(q));
    std::set<uint32_t> values(sbr.attrArray().begin(), sbr.attrArray().end());
    bool sawRepeated = false;
    for (uint32_t value : values) {
        for (Occurrence occ : {Occurrence::kEnvelope, Occurrence::kUppermost, Occurrence::kLowermost}) {
            UnitExtent got = unitExtent(q, value, occ).value();
            UnitExtent want = referenceExtent(sbr, value, occ);
            ASSERT_EQ(got.width, want.width);
            ASSERT_EQ(got.height, want.height);
            for (uint64_t c = 0; c < want.runs.size(); ++c) {
                ASSERT_EQ(got.runs[c], want.runs[c]) << "value " << value << " column " << c;
                sawRepeated |= want.runs[c] > 1;
                if (!want.runs[c]) continue;
                ASSERT_EQ(got.bottom[c], want.bottom[c]) << "value " << value << " column " << c;
                ASSERT_EQ(got.top[c], want.top[c]) << "value " << value << " column " << c;
            }
        }
        // The grids: NaN exactly where absent, heights as doubles.
        const UnitExtent want = referenceExtent(sbr, value, Occurrence::kEnvelope);
        expectGrid(layerSurface(q, value, SurfaceSide::kTop).value(), want, [&](uint64_t c) { return want.top[c]; });
        expectGrid(layerSurface(q, value, SurfaceSide::kBottom).value(), want,
                   [&](uint64_t c) { return want.bottom[c]; });
    }
    EXPECT_TRUE(sawRepeated) << "every case repeats a material in some column";
}

INSTANTIATE_TEST_SUITE_P(
    Layered, SurfaceTest,
    ::testing::Values(SurfaceCase{"default", layered({32, 32, 32}, 6, 5, 1)},
                      SurfaceCase{"repeated", layered({37, 29, 24}, 8, 3, 11)},
                      SurfaceCase{"repeated_no_air", layered({40, 23, 40}, 10, 2, 5, AttrType::kU8, false)},
                      SurfaceCase{"u16", layered({31, 33, 50}, 7, 4, 3, AttrType::kU16)},
                      SurfaceCase{"u32_thin", layered({17, 64, 19}, 9, 3, 8, AttrType::kU32)},
                      SurfaceCase{"no_merge", layered({37, 29, 24}, 8, 3, 11), false, false},
                      SurfaceCase{"no_absorb", layered({37, 29, 24}, 8, 3, 12), true, false},
                      SurfaceCase{"strip", layered({1, 45, 40}, 10, 3, 6)}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Surface, AbsentValueHasNoColumns) {
    Volume v = test::makeLayered(layered({16, 16, 16}, 4, 3, 2));
    QuadStack q = buildQuadStack(v.view()).value();
    UnitExtent e = unitExtent(q, 200).value();
    EXPECT_EQ(e.presentColumns(), 0u);
    SurfaceGrid g = layerSurface(q, 200, SurfaceSide::kTop).value();
    for (double z : g.z) EXPECT_TRUE(std::isnan(z));
}

TEST(Surface, ConstantVolumeIsEverywhere) {
    Volume v = test::makeConstant({9, 7, 5}, AttrType::kU8, 3);
    QuadStack q = buildQuadStack(v.view()).value();
    UnitExtent e = unitExtent(q, 3).value();
    EXPECT_EQ(e.presentColumns(), 63u);
    for (uint64_t c = 0; c < 63; ++c) {
        EXPECT_EQ(e.bottom[c], 0u);
        EXPECT_EQ(e.top[c], 5u);
        EXPECT_EQ(e.runs[c], 1u);
    }
}

TEST(Surface, WorldCoordinatesGoThroughTheGeoreference) {
    Volume v = test::makeLayered(layered({20, 18, 24}, 6, 4, 7));
    Sbr sbr = buildSbr(v.view()).value();
    QuadStack q = buildQuadStack(sbr).value();
    EXPECT_EQ(layerSurfaceWorld(q, 1, SurfaceSide::kTop).status().code(), ErrorCode::kInvalidArgument);
    for (VerticalAxis axis : {VerticalAxis::kUp, VerticalAxis::kDown}) {
        Georeference g = Georeference::fromOriginSpacing({120000, 480000, -30}, {100, 50, 0.5}, 15.0, axis);
        q.setGeoref(g);
        const uint32_t value = sbr.attrs(0)[0];
        const UnitExtent want = referenceExtent(sbr, value, Occurrence::kEnvelope);
        expectGrid(layerSurfaceWorld(q, value, SurfaceSide::kTop).value(), want, [&](uint64_t c) {
            return axis == VerticalAxis::kUp ? -30 + 0.5 * want.top[c] : -30 - 0.5 * want.top[c];
        });
        const auto gt = columnGeotransform(g).value();
        const Vec3 corner = voxelToCrs(g, {3, 5, 0});
        EXPECT_NEAR(gt[0] + 3 * gt[1] + 5 * gt[2], corner[0], 1e-9);
        EXPECT_NEAR(gt[3] + 3 * gt[4] + 5 * gt[5], corner[1], 1e-9);
    }
    Georeference tilted;
    tilted.voxelToCrs[2] = 0.1;  // X depends on k
    q.setGeoref(tilted);
    EXPECT_EQ(layerSurfaceWorld(q, 1, SurfaceSide::kTop).status().code(), ErrorCode::kUnsupported);
}

}  // namespace
}  // namespace qs
