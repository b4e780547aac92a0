// Round trips of the QuadStack build, bit-exact, over shapes x types x kinds x options.
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

enum class Kind { kLayered, kLayeredNoAir, kConstant, kSingleLayer, kNoise, kManyRuns };

std::string kindName(Kind k) {
    switch (k) {
        case Kind::kLayered: return "layered";
        case Kind::kLayeredNoAir: return "layeredNoAir";
        case Kind::kConstant: return "constant";
        case Kind::kSingleLayer: return "singleLayer";
        case Kind::kNoise: return "noise";
        case Kind::kManyRuns: return "manyRuns";
    }
    return "?";
}

Volume makeVolume(Kind kind, Dims dims, AttrType type, uint64_t seed) {
    test::LayeredParams p;
    p.dims = dims;
    p.type = type;
    p.seed = seed;
    switch (kind) {
        case Kind::kLayered: return test::makeLayered(p);
        case Kind::kLayeredNoAir:
            p.air = false;
            p.layers = 9;
            return test::makeLayered(p);
        case Kind::kConstant: return test::makeConstant(dims, type, type == AttrType::kU32 ? 0xFFFFFFFEu : 7);
        case Kind::kSingleLayer:
            p.layers = 1;
            p.fault = false;
            return test::makeLayered(p);
        case Kind::kNoise: return test::makeNoise(dims, type, 3, seed);
        case Kind::kManyRuns: return test::makeManyRuns(dims, type, seed);
    }
    return {};
}

// Builds, validates, decodes, compares voxel for voxel; checks that the stats add up.
void checkRoundTrip(const Volume& v, const BuildOptions& opt) {
    BuildStats st;
    auto q = buildQuadStack(v.view(), opt, &st);
    ASSERT_TRUE(q) << q.status().toString();
    Status s = validateStructure(*q);
    ASSERT_TRUE(s) << s.toString();
    s = validateInvariant(*q);
    ASSERT_TRUE(s) << s.toString();
    auto back = q->decode();
    ASSERT_TRUE(back) << back.status().toString();
    auto diff = firstDifference(v.view(), back->view());
    ASSERT_FALSE(diff.has_value()) << "voxel " << *diff << " differs";
    // Build statistics add up and agree with a summary of the result.
    EXPECT_EQ(st.totalBytes, st.treeBytes + st.gstackBytes + st.heightfieldDirBytes + st.heightfieldDataBytes +
                                 st.paletteBytes + st.brickDirBytes + st.brickDataBytes);
    EXPECT_EQ(st.bricks, q->brickCount());
    EXPECT_EQ(st.totalBytes, q->coreBytes());
    EXPECT_EQ(st.intervals, st.terminalIntervals + st.wildcardIntervals);
    EXPECT_EQ(st.intervals, q->intervalCount());
    EXPECT_EQ(st.nodes, q->nodeCount());
    EXPECT_EQ(st.heightfields, q->heightfieldCount());
    EXPECT_LE(st.leaves, st.nodes);
    EXPECT_EQ(st.voxels, v.dims().voxels());
    const BuildStats sum = summarize(*q);
    EXPECT_EQ(sum.totalBytes, st.totalBytes);
    EXPECT_EQ(sum.leaves, st.leaves);
    EXPECT_EQ(sum.emptyNodes, st.emptyNodes);
    EXPECT_EQ(sum.depth, st.depth);
    EXPECT_EQ(sum.inlineTops, st.inlineTops);
    EXPECT_EQ(sum.heightfieldSamples, st.heightfieldSamples);
    EXPECT_EQ(sum.terminalIntervals, st.terminalIntervals);
}

using RoundTripParam = std::tuple<Kind, Dims, AttrType>;

class RoundTrip : public ::testing::TestWithParam<RoundTripParam> {
protected:
    // The parameter's volume, seeded.
    Volume volume(uint64_t seed) const {
        const auto [kind, dims, type] = GetParam();
        return makeVolume(kind, dims, type, seed);
    }
};

TEST_P(RoundTrip, BitExact) { checkRoundTrip(volume(17), {}); }

TEST_P(RoundTrip, BitExactWithoutAbsorb) { checkRoundTrip(volume(23), {.absorbPinchOuts = false}); }

TEST_P(RoundTrip, BitExactSubdivisionOnly) { checkRoundTrip(volume(29), {.merge = false}); }

TEST_P(RoundTrip, DeterministicAcrossThreadCounts) {
    const Volume v = volume(31);
    BuildOptions one, two;
    one.threads = 1;
    two.threads = 3;
    auto a = serialize(buildQuadStack(v.view(), one).value()).value();
    auto b = serialize(buildQuadStack(v.view(), two).value()).value();
    EXPECT_EQ(a, b);
}

std::string paramName(const ::testing::TestParamInfo<RoundTripParam>& info) {
    const auto [kind, dims, type] = info.param;
    return kindName(kind) + "_" + std::to_string(dims.w) + "x" + std::to_string(dims.h) + "x" +
           std::to_string(dims.d) + "_" + std::string(attrTypeName(type));
}

const Dims kShapes[] = {{1, 1, 1}, {1, 37, 21}, {29, 1, 21}, {64, 64, 48}, {53, 27, 33}, {2, 2, 2}, {3, 130, 9}};

INSTANTIATE_TEST_SUITE_P(Shapes, RoundTrip,
                         ::testing::Combine(::testing::Values(Kind::kLayered, Kind::kLayeredNoAir, Kind::kConstant,
                                                              Kind::kSingleLayer, Kind::kNoise, Kind::kManyRuns),
                                            ::testing::ValuesIn(kShapes),
                                            ::testing::Values(AttrType::kU8, AttrType::kU16, AttrType::kU32)),
                         paramName);

// The named shapes at full size, u8.
class LargeShapes : public ::testing::TestWithParam<std::tuple<Kind, Dims>> {};

std::string largeName(const ::testing::TestParamInfo<std::tuple<Kind, Dims>>& info) {
    const auto& [kind, dims] = info.param;
    return kindName(kind) + "_" + std::to_string(dims.w) + "x" + std::to_string(dims.h) + "x" + std::to_string(dims.d);
}

TEST_P(LargeShapes, BitExact) {
    const auto [kind, dims] = GetParam();
    checkRoundTrip(makeVolume(kind, dims, AttrType::kU8, 5), BuildOptions{});
}

INSTANTIATE_TEST_SUITE_P(
    Named, LargeShapes,
    ::testing::Combine(::testing::Values(Kind::kLayered, Kind::kManyRuns),
                       ::testing::Values(Dims{200, 120, 64}, Dims{513, 257, 33}, Dims{1, 300, 64}, Dims{300, 1, 64})),
    largeName);

TEST(Build, ManySeededLayeredVolumes) {
    for (uint64_t seed = 1; seed <= 60; ++seed) {
        test::LayeredParams p;
        p.seed = seed;
        p.dims = {uint32_t(20 + seed % 23), uint32_t(17 + seed % 19), uint32_t(16 + seed % 29)};
        p.layers = uint32_t(3 + seed % 9);
        p.materials = uint32_t(2 + seed % 6);  // few materials: repeats are frequent
        p.pinchOuts = seed % 3 != 0;
        p.fault = seed % 2 == 0;
        p.air = seed % 4 != 0;
        SCOPED_TRACE("seed " + std::to_string(seed));
        checkRoundTrip(test::makeLayered(p), BuildOptions{});
    }
}

TEST(Build, NoiseStaysLosslessAndBounded) {
    // White noise: every column differs, the tree goes down to single columns, and long
    // sequences take the heuristic matching path.
    const Volume v = test::makeNoise({96, 80, 64}, AttrType::kU8, 4, 99);
    BuildStats st;
    BuildOptions opt;
    auto q = buildQuadStack(v.view(), opt, &st);
    ASSERT_TRUE(q);
    EXPECT_GT(st.mergesHeuristic, 0u);
    EXPECT_FALSE(firstDifference(v.view(), q->decode()->view()).has_value());
}

TEST(Build, HundredsOfRunsPerColumn) {
    const Volume v = test::makeManyRuns({40, 36, 600}, AttrType::kU16, 3);
    BuildStats st;
    auto q = buildQuadStack(v.view(), {}, &st);
    ASSERT_TRUE(q);
    EXPECT_GE(st.maxRunsPerColumn, 200u);
    EXPECT_FALSE(firstDifference(v.view(), q->decode()->view()).has_value());
}

TEST(Build, AbsorbingPinchOutsCollapsesTheTree) {
    // One unit missing in half of the plane: with absorption the whole volume is one
    // gstack; without it the quadtree follows the pinch-out boundary.
    Volume v = Volume::create({{64, 64, 30}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < 64; ++y)
        for (uint32_t x = 0; x < 64; ++x)
            for (uint32_t z = 0; z < 30; ++z) {
                const uint32_t t1 = 8 + (x + y) / 16, t2 = x + y < 60 ? t1 : t1 + 4 + x % 3;
                v.set(x, y, z, z < t1 ? 1 : z < t2 ? 2 : 3);
            }
    BuildStats with, without;
    BuildOptions a, b;
    a.collapseLeaves = false;
    b.absorbPinchOuts = false;
    b.collapseLeaves = false;
    auto qa = buildQuadStack(v.view(), a, &with).value();
    auto qb = buildQuadStack(v.view(), b, &without).value();
    EXPECT_EQ(with.nodes, 1u);
    EXPECT_GT(without.nodes, 16u);
    EXPECT_GT(with.absorbedGaps, 0u);
    EXPECT_LT(with.totalBytes, without.totalBytes);
    EXPECT_FALSE(firstDifference(v.view(), qa.decode()->view()).has_value());
    EXPECT_FALSE(firstDifference(v.view(), qb.decode()->view()).has_value());
}

TEST(Build, CollapsingLeavesKeepsTheCheaperTree) {
    // Lenses of two different materials in a checkerboard of 2x2 cells: the gaps differ
    // ([2] against [4]), so absorption cannot help, but one leaf [1, 2, 4, 3] with zero
    // thicknesses can.
    Volume v = Volume::create({{32, 32, 20}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 0; x < 32; ++x)
            for (uint32_t z = 0; z < 20; ++z) {
                const uint32_t lens = ((x / 2 + y / 2) % 2) ? 2 : 4;
                v.set(x, y, z, z < 6 ? 1 : z < 9 + (x % 3) ? lens : 3);
            }
    BuildOptions on, off;
    off.collapseLeaves = false;
    BuildStats a, b;
    auto qa = buildQuadStack(v.view(), on, &a).value();
    auto qb = buildQuadStack(v.view(), off, &b).value();
    EXPECT_GT(a.collapsedNodes, 0u);
    EXPECT_EQ(b.collapsedNodes, 0u);
    EXPECT_LT(a.nodes, b.nodes);
    EXPECT_LT(a.totalBytes, b.totalBytes);
    EXPECT_FALSE(firstDifference(v.view(), qa.decode()->view()).has_value());
    EXPECT_FALSE(firstDifference(v.view(), qb.decode()->view()).has_value());
    EXPECT_TRUE(validateInvariant(qa));
}

}  // namespace
}  // namespace qs
