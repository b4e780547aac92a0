// Lossy builds: the error bounds hold at every sample and voxel, the tops stay ordered,
// the reported errors are the measured ones, and E = 0 is bit-exact.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

struct VolumeCase {
    const char* name;
    Volume (*make)();
};

Volume layeredU8() { return test::makeLayered({}); }
Volume layeredU16() { return test::makeLayered({{40, 23, 31}, AttrType::kU16, 6, 5, true, true, true, 2}); }
Volume layeredSmall() { return test::makeLayered({{9, 7, 12}, AttrType::kU16, 4, 3, true, true, true, 3}); }
Volume layeredNoAir() { return test::makeLayered({{37, 29, 24}, AttrType::kU8, 8, 6, true, false, false, 11}); }
Volume layeredU32() { return test::makeLayered({{21, 34, 40}, AttrType::kU32, 7, 4, true, true, true, 5}); }
Volume noise() { return test::makeNoise({17, 9, 13}, AttrType::kU8, 3, 5); }
Volume manyRuns() { return test::makeManyRuns({20, 15, 200}, AttrType::kU8, 4); }

const VolumeCase kVolumes[] = {{"layeredU8", layeredU8},       {"layeredU16", layeredU16}, {"layeredSmall", layeredSmall},
                               {"layeredNoAir", layeredNoAir}, {"layeredU32", layeredU32}, {"noise", noise},
                               {"manyRuns", manyRuns}};

// Measured against the input, voxel by voxel: the distance along z to the nearest input
// voxel holding the new value (the definition in qs/lossy.h).
struct Measured {
    uint64_t changed = 0, unmatched = 0, matched = 0;
    uint32_t maxVoxelError = 0, maxValueError = 0;
    double sumVoxelError = 0, sqValueError = 0;
};

Measured measure(const Volume& in, const Volume& out) {
    Measured m;
    const Dims d = in.dims();
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x)
            for (uint32_t z = 0; z < d.d; ++z) {
                const uint32_t a = in.at(x, y, z), b = out.at(x, y, z);
                if (a == b) {
                    ++m.matched;
                    continue;
                }
                ++m.changed;
                const uint32_t diff = a > b ? a - b : b - a;
                m.maxValueError = std::max(m.maxValueError, diff);
                m.sqValueError += double(diff) * diff;
                uint32_t best = UINT32_MAX;
                for (uint32_t k = 0; k < d.d; ++k)
                    if (in.at(x, y, k) == b) best = std::min(best, k > z ? k - z : z - k);
                if (best == UINT32_MAX) {
                    ++m.unmatched;
                } else {
                    ++m.matched;
                    m.sumVoxelError += best;
                    m.maxVoxelError = std::max(m.maxVoxelError, best);
                }
            }
    return m;
}

void expectReportMatches(const LossyReport& r, const Measured& m, const Volume& in) {
    EXPECT_EQ(r.voxels, in.dims().voxels());
    EXPECT_EQ(r.changedVoxels, m.changed);
    EXPECT_EQ(r.unmatchedVoxels, m.unmatched);
    EXPECT_EQ(r.maxVoxelError, m.maxVoxelError);
    EXPECT_NEAR(r.meanVoxelError, m.matched ? m.sumVoxelError / double(m.matched) : 0, 1e-9);
    EXPECT_EQ(r.maxValueError, m.maxValueError);
    const double rmse = std::sqrt(m.sqValueError / double(in.dims().voxels()));
    EXPECT_NEAR(r.rmse, rmse, 1e-12 * std::max(1.0, rmse));
    EXPECT_NEAR(r.changedFraction, double(m.changed) / double(in.dims().voxels()), 1e-12);
    EXPECT_EQ(r.lossy, m.changed > 0);
}

struct Built {
    QuadStack q;
    BuildStats stats;
    Volume decoded;
};

// collapse: the cost-based collapse of leaf children depends on the heights, so a test
// that compares the lossy tree with the lossless one node for node turns it off. Brick
// leaves (which replace heights by voxels where cheaper) are off: these tests measure heights.
Built build(const Volume& v, const LossyOptions& lossy, CodecChoice codec = CodecChoice::kAuto, bool collapse = true) {
    BuildOptions o;
    o.brickLeaves = false;
    o.lossy = lossy;
    o.collapseLeaves = collapse;
    o.heightfields.codec = codec;
    Built b;
    auto q = buildQuadStack(v.view(), o, &b.stats);
    EXPECT_TRUE(q) << q.status().toString();
    b.q = std::move(q).value();
    EXPECT_TRUE(validateStructure(b.q)) << validateStructure(b.q).toString();
    Status inv = validateInvariant(b.q);
    EXPECT_TRUE(inv) << inv.toString();
    b.decoded = b.q.decode().value();
    return b;
}

// Tops of the intervals met along the root-to-leaf path of column (x, y), in path order.
std::vector<uint32_t> pathTops(const QuadStack& q, uint32_t x, uint32_t y) {
    const auto& s = q.sections();
    std::vector<uint32_t> tops;
    layout::Rect path[layout::kMaxDepth];
    path[0] = {0, 0, q.dims().w, q.dims().h};
    uint32_t node = 0;
    for (uint32_t depth = 0;; ++depth) {
        for (uint32_t i = s.nodes[node].firstInterval; i < s.nodes[node + 1].firstInterval; ++i) {
            const uint32_t t = s.intervals[i].top;
            if (t & layout::kInlineTop) {
                tops.push_back(t & layout::kMaxInlineHeight);
                continue;
            }
            const auto& rec = s.heightfields[t];
            const layout::Rect& r = path[rec.depth];
            tops.push_back(heightfieldSample(rec, s.heightfieldData.data() + rec.offset, r.w, x - r.x0, y - r.y0));
        }
        const uint32_t child = s.nodes[node].firstChild;
        if (!child) return tops;
        const uint32_t ci = layout::childIndexOf(path[depth], x, y);
        path[depth + 1] = layout::childRect(path[depth], ci);
        node = child + ci;
    }
}

using Param = std::tuple<int, uint32_t>;  // volume, E

class HeightErrorTest : public ::testing::TestWithParam<Param> {};

TEST_P(HeightErrorTest, BoundHoldsAtEverySampleAndVoxel) {
    const auto [vi, E] = GetParam();
    const Volume v = kVolumes[vi].make();
    const Built exact = build(v, {}, CodecChoice::kAuto, false);
    const Built lossy = build(v, {E, 0, 0}, CodecChoice::kAuto, false);
    // The tree is the lossless one: only heights changed.
    const auto& a = exact.q.sections();
    const auto& b = lossy.q.sections();
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (size_t i = 0; i < a.nodes.size(); ++i) {
        EXPECT_EQ(a.nodes[i].firstChild, b.nodes[i].firstChild);
        EXPECT_EQ(a.nodes[i].firstInterval, b.nodes[i].firstInterval);
    }
    ASSERT_EQ(a.intervals.size(), b.intervals.size());
    for (size_t i = 0; i < a.intervals.size(); ++i) { EXPECT_EQ(a.intervals[i].attr, b.intervals[i].attr); }
    // |h' - h| <= E at every sample of every heightfield; the last top stays d.
    const Dims d = v.dims();
    uint32_t maxErr = 0;
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            const auto ta = pathTops(exact.q, x, y), tb = pathTops(lossy.q, x, y);
            ASSERT_EQ(ta.size(), tb.size());
            for (size_t i = 0; i < ta.size(); ++i) {
                const uint32_t e = ta[i] > tb[i] ? ta[i] - tb[i] : tb[i] - ta[i];
                ASSERT_LE(e, E) << "column (" << x << ", " << y << ") top " << i;
                maxErr = std::max(maxErr, e);
                if (ta[i] == d.d) { EXPECT_EQ(tb[i], d.d); }
            }
        }
    EXPECT_EQ(lossy.stats.lossy.maxHeightError, maxErr);
    EXPECT_LE(lossy.stats.lossy.meanHeightError, double(E));
    const Measured m = measure(v, lossy.decoded);
    EXPECT_LE(m.maxVoxelError, E);
    EXPECT_EQ(m.unmatched, 0u);
    expectReportMatches(lossy.stats.lossy, m, v);
    // Grid indices are never wider than heights; the grid costs two header words.
    EXPECT_LE(lossy.stats.heightfieldDataBytes,
              exact.stats.heightfieldDataBytes + 4 * detail::kBlockQuantWords * exact.stats.heightfields);
    // Through a file, with mipmaps, the same volume comes back.
    QuadStack q = lossy.q;
    ASSERT_TRUE(ensureMipmaps(q));
    auto back = readMemory(serialize(q).value());
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_FALSE(firstDifference(lossy.decoded.view(), back->decode().value().view()).has_value());
    EXPECT_TRUE(verifyMipmaps(*back));
    // With the collapse on (the default), the tree may differ; the voxel bound holds.
    const Built collapsed = build(v, {E, 0, 0});
    const Measured mc = measure(v, collapsed.decoded);
    EXPECT_LE(mc.maxVoxelError, E);
    EXPECT_EQ(mc.unmatched, 0u);
    expectReportMatches(collapsed.stats.lossy, mc, v);
}

INSTANTIATE_TEST_SUITE_P(Volumes, HeightErrorTest,
                         ::testing::Combine(::testing::Range(0, int(std::size(kVolumes))), ::testing::Values(1u, 2u, 4u)),
                         [](const ::testing::TestParamInfo<Param>& i) {
                             return std::string(kVolumes[std::get<0>(i.param)].name) + "_E" +
                                    std::to_string(std::get<1>(i.param));
                         });

class LosslessTest : public ::testing::TestWithParam<int> {};

TEST_P(LosslessTest, ZeroErrorIsBitExact) {
    const Volume v = kVolumes[GetParam()].make();
    const Built exact = build(v, {});
    const Built zero = build(v, {0, 0, 0});
    EXPECT_FALSE(firstDifference(v.view(), zero.decoded.view()).has_value());
    EXPECT_EQ(serialize(exact.q).value(), serialize(zero.q).value());
    EXPECT_FALSE(zero.stats.lossy.lossy);
    // A thickness of 1 folds nothing either.
    const Built one = build(v, {0, 1, 0});
    EXPECT_FALSE(firstDifference(v.view(), one.decoded.view()).has_value());
}

INSTANTIATE_TEST_SUITE_P(Volumes, LosslessTest, ::testing::Range(0, int(std::size(kVolumes))));

class ThicknessTest : public ::testing::TestWithParam<std::tuple<int, uint32_t>> {};

TEST_P(ThicknessTest, ThinRunsFoldAndTheReportIsExact) {
    const auto [vi, T] = GetParam();
    const Volume v = kVolumes[vi].make();
    const Built b = build(v, {0, T, 0});
    const Dims d = v.dims();
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            std::vector<ColumnRun> runs;
            ASSERT_TRUE(b.q.column(x, y, runs));
            if (runs.size() < 2) continue;
            for (const ColumnRun& r : runs) ASSERT_GE(r.top - r.bottom, T) << "column (" << x << ", " << y << ")";
        }
    // Folds can cascade (a thin run grown by a thin neighbour folds again), so the voxel
    // error is not bounded by T: it is measured and reported.
    const Measured m = measure(v, b.decoded);
    expectReportMatches(b.stats.lossy, m, v);
    EXPECT_EQ(m.unmatched, 0u);
    EXPECT_LE(b.stats.lossy.runsAfter, b.stats.lossy.runsBefore);
}

INSTANTIATE_TEST_SUITE_P(Volumes, ThicknessTest,
                         ::testing::Combine(::testing::Range(0, int(std::size(kVolumes))), ::testing::Values(2u, 3u, 5u)));

// A quantised scalar field: per layer a value that drifts by a few units across the plane.
Volume scalarField() {
    Volume v = Volume::create({{24, 20, 18}, AttrType::kU16, std::nullopt}).value();
    for (uint32_t y = 0; y < 20; ++y)
        for (uint32_t x = 0; x < 24; ++x)
            for (uint32_t z = 0; z < 18; ++z) {
                const uint32_t layer = (z + (x + y) / 9) / 4;
                v.set(x, y, z, 1000 + 10 * layer + (x / 6 + y / 5 + z / 7) % 4);
            }
    return v;
}

class ToleranceTest : public ::testing::TestWithParam<uint32_t> {};

TEST_P(ToleranceTest, ValuesMoveAtMostA) {
    const uint32_t A = GetParam();
    const Volume v = scalarField();
    const Built b = build(v, {0, 0, A});
    const Measured m = measure(v, b.decoded);
    EXPECT_LE(m.maxValueError, A);
    expectReportMatches(b.stats.lossy, m, v);
    EXPECT_LT(b.stats.lossy.valuesAfter, b.stats.lossy.valuesBefore);
    EXPECT_GT(b.stats.lossy.psnr, 0.0);
    EXPECT_TRUE(std::isfinite(b.stats.lossy.psnr));
    const Built exact = build(v, {});
    EXPECT_LE(b.stats.nodes, exact.stats.nodes);
}

INSTANTIATE_TEST_SUITE_P(Tolerances, ToleranceTest, ::testing::Values(1u, 2u, 5u));

TEST(Lossy, AllTransformsTogether) {
    for (const VolumeCase& vc : kVolumes) {
        const Volume v = vc.make();
        const Built b = build(v, {2, 3, 1});
        const Measured m = measure(v, b.decoded);
        expectReportMatches(b.stats.lossy, m, v);
    }
    const Volume s = scalarField();
    const Built b = build(s, {1, 2, 2});
    expectReportMatches(b.stats.lossy, measure(s, b.decoded), s);
}

TEST(Lossy, NodataIsNeverMerged) {
    Volume v = scalarField();
    v.setNodata(1001);
    auto sbr = buildSbr(v.view()).value();
    LossyReport r;
    auto out = applyLossy(sbr, {0, 0, 5}, &r);
    ASSERT_TRUE(out);
    const auto& before = sbr.attrArray();
    const auto& after = out->attrArray();
    const bool hadNodata = std::find(before.begin(), before.end(), 1001u) != before.end();
    EXPECT_EQ(hadNodata, std::find(after.begin(), after.end(), 1001u) != after.end());
    // The quantiser itself: monotone, within E, exact at 0 and d.
    for (uint32_t E : {1u, 2u, 4u, 7u})
        for (uint32_t dd : {1u, 5u, 9u, 100u})
            for (uint32_t t = 0; t <= dd; ++t) {
                const uint32_t q = quantizeTop(t, E, dd);
                EXPECT_LE(q > t ? q - t : t - q, E);
                EXPECT_LE(q, dd);
                if (t) { EXPECT_LE(quantizeTop(t - 1, E, dd), q); }
            }
    EXPECT_EQ(quantizeTop(0, 3, 50), 0u);
    EXPECT_EQ(quantizeTop(50, 3, 50), 50u);
}

}  // namespace
}  // namespace qs
