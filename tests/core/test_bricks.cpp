// Brick leaves (format 1.1, feature Brick_Intervals; spec §15.3): the builder chooses them
// where stacks cost more, every query answers the input voxel for voxel, the file round
// trips and validates, and where no brick pays (layered volumes, brickLeaves off) the
// build is what it was without them.
#include <gtest/gtest.h>

#include <random>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

BuildOptions withBricks(bool on) {
    BuildOptions o;
    o.threads = 2;
    o.brickLeaves = on;
    return o;
}

// A noise block in one corner of a layered volume: bricks there, stacks elsewhere.
Volume mixedVolume(AttrType type) {
    test::LayeredParams p;
    p.dims = {53, 37, 29};
    p.type = type;
    Volume v = test::makeLayered(p);
    std::mt19937 rng(5);
    for (uint32_t z = 3; z < 25; ++z)
        for (uint32_t y = 0; y < 20; ++y)
            for (uint32_t x = 0; x < 30; ++x) v.set((uint64_t(z) * 37 + y) * 53 + x, rng() % 40);
    return v;
}

void expectExact(const QuadStack& q, const Volume& v) {
    auto back = q.decode(2);
    ASSERT_TRUE(back) << back.status().toString();
    ASSERT_EQ(back->byteSize(), v.byteSize());
    ASSERT_EQ(0, std::memcmp(back->data(), v.data(), v.byteSize())) << "decode differs from the input";
    const Dims d = v.dims();
    std::mt19937 rng(11);
    for (int i = 0; i < 20000; ++i) {
        const uint32_t x = rng() % d.w, y = rng() % d.h, z = rng() % d.d;
        ASSERT_EQ(q.sampleUnchecked(x, y, z), v.view().at((uint64_t(z) * d.h + y) * d.w + x)) << x << "," << y << "," << z;
    }
    std::vector<ColumnRun> runs;
    for (uint32_t y = 0; y < d.h; y += 3)
        for (uint32_t x = 0; x < d.w; x += 2) {
            ASSERT_TRUE(q.column(x, y, runs));
            uint32_t z = 0;
            for (size_t k = 0; k < runs.size(); ++k) {
                ASSERT_EQ(runs[k].bottom, z);
                if (k) {
                    ASSERT_NE(runs[k].value, runs[k - 1].value) << "equal neighbours are merged";
                }
                for (; z < runs[k].top; ++z) ASSERT_EQ(runs[k].value, v.view().at((uint64_t(z) * d.h + y) * d.w + x));
            }
            ASSERT_EQ(z, d.d);
        }
    const Box box{d.w / 5, d.h / 6, 1, d.w - 2, d.h - 1, d.d - 1};
    auto part = q.decodeBox(box, 1);
    ASSERT_TRUE(part);
    for (uint32_t z = box.z0; z < box.z1; ++z)
        for (uint32_t y = box.y0; y < box.y1; ++y)
            for (uint32_t x = box.x0; x < box.x1; ++x)
                ASSERT_EQ(part->view().at((uint64_t(z - box.z0) * (box.y1 - box.y0) + (y - box.y0)) * (box.x1 - box.x0) + (x - box.x0)),
                          v.view().at((uint64_t(z) * d.h + y) * d.w + x));
}

class BrickLeaves : public ::testing::TestWithParam<AttrType> {};

TEST_P(BrickLeaves, MixedVolumeIsExactSmallerAndRoundTrips) {
    const Volume v = mixedVolume(GetParam());
    BuildStats with, without;
    auto q = buildQuadStack(v.view(), withBricks(true), &with);
    auto plain = buildQuadStack(v.view(), withBricks(false), &without);
    ASSERT_TRUE(q && plain);
    EXPECT_GT(q->brickCount(), 0u);
    EXPECT_EQ(plain->brickCount(), 0u);
    EXPECT_LT(q->coreBytes(), plain->coreBytes());
    EXPECT_EQ(with.totalBytes, q->coreBytes());
    EXPECT_EQ(with.bricks, q->brickCount());
    EXPECT_GT(with.brickDataBytes, 0u);
    ASSERT_TRUE(validateStructure(*q));
    ASSERT_TRUE(validateInvariant(*q));
    expectExact(*q, v);
    // The file: format 1.1 with FEAT bit 4, read back with full validation.
    auto bytes = serialize(*q);
    ASSERT_TRUE(bytes);
    ReadOptions ro;
    ro.checkInvariant = true;
    FileInfo info;
    auto back = readMemory(*bytes, ro, &info);
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_EQ(info.minor, 1);
    EXPECT_EQ(info.features, kFeatureBricks);
    expectExact(*back, v);
    EXPECT_EQ(summarize(*back).brickDataBytes, with.brickDataBytes);
}

INSTANTIATE_TEST_SUITE_P(Types, BrickLeaves, ::testing::Values(AttrType::kU8, AttrType::kU16, AttrType::kU32),
                         [](const auto& info) { return std::string(attrTypeName(info.param)); });

TEST(BrickLeaves, NoiseBecomesOneBrick) {
    const Volume v = test::makeNoise({40, 33, 21}, AttrType::kU8, 200, 9);
    auto q = buildQuadStack(v.view(), withBricks(true));
    ASSERT_TRUE(q);
    EXPECT_EQ(q->nodeCount(), 1u) << "the root is the brick leaf";
    EXPECT_EQ(q->brickCount(), 1u);
    expectExact(*q, v);
}

// Flat slabs (one value over the whole plane) at the bottom, in the middle and at the top of
// a noise volume, as a battery's collectors and separator: no brick holds them, whether the
// root's stack or a brick leaf's cut takes them out; exact, and smaller than the same noise
// without the slabs.
TEST_P(BrickLeaves, FlatSlabsAreCutOutOfBricks) {
    const Dims d{37, 29, 43};
    Volume v = test::makeNoise(d, GetParam(), 200, 4);
    auto slab = [&](uint32_t z0, uint32_t z1, uint32_t value) {
        for (uint32_t z = z0; z < z1; ++z)
            for (uint64_t i = 0; i < uint64_t(d.w) * d.h; ++i) v.set(uint64_t(z) * d.w * d.h + i, value);
    };
    slab(0, 3, 201), slab(20, 25, 202), slab(39, 43, 203);
    auto q = buildQuadStack(v.view(), withBricks(true));
    ASSERT_TRUE(q) << q.status().toString();
    ASSERT_GE(q->brickCount(), 2u);
    // No brick holds a slice of a slab: the noise between them is in bricks, the slabs are
    // terminal intervals (of the root or of the brick leaves).
    const auto& s = q->sections();
    for (uint32_t k = 0; k < q->brickCount(); ++k) {
        const uint32_t z0 = s.bricks[k].z0, z1 = z0 + s.bricks[k].depth;
        EXPECT_TRUE((z0 >= 3 && z1 <= 20) || (z0 >= 25 && z1 <= 39)) << "brick " << k << " over [" << z0 << ", " << z1 << ")";
    }
    // Here the root's stack takes the bottom and top slabs, and each brick leaf cuts the
    // middle one out: a leaf of brick, slab, brick.
    bool cut = false;
    for (uint64_t n = 0; n < q->nodeCount(); ++n) {
        bool brick = false, terminal = false;
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            brick |= layout::isBrickAttr(s.intervals[i].attr);
            terminal |= !layout::isBrickAttr(s.intervals[i].attr) && s.intervals[i].attr != layout::kWildcard;
        }
        cut |= brick && terminal;
    }
    EXPECT_TRUE(cut) << "no leaf holds both a brick and a slab";
    ASSERT_TRUE(validateStructure(*q));
    ASSERT_TRUE(validateInvariant(*q));
    expectExact(*q, v);
    auto back = readMemory(serialize(*q).value());
    ASSERT_TRUE(back) << back.status().toString();
    expectExact(*back, v);
    // Without the slabs' voxels to cut (noise there too) the leaf is one brick, larger.
    Volume noisy = test::makeNoise(d, GetParam(), 200, 4);
    auto one = buildQuadStack(noisy.view(), withBricks(true));
    ASSERT_TRUE(one);
    EXPECT_EQ(one->brickCount(), 1u);
    EXPECT_LT(q->coreBytes(), one->coreBytes());
}

// The early give-up on stacks (BuildOptions::earlyBricks): a volume where every column has
// its own sequence (noise, with flat slabs to cut out) becomes, without the tree, one brick
// leaf, exact and here smaller than what the tree and addBrickLeaves give; a layered plane
// as large is not touched (the same bytes).
TEST(BrickLeaves, EarlyBricksGiveTheTreesResult) {
    struct Vol {
        const char* name;
        Volume v;
        bool early;
    };
    std::vector<Vol> vols;
    for (const AttrType t : {AttrType::kU8, AttrType::kU16}) {
        const Dims d{160, 140, 22};
        Volume v = test::makeNoise(d, t, t == AttrType::kU8 ? 12 : 300, 3);
        for (uint32_t z : {0u, 1u, 10u, 21u})
            for (uint64_t i = 0; i < uint64_t(d.w) * d.h; ++i) v.set(uint64_t(z) * d.w * d.h + i, 7 + z);
        vols.push_back({t == AttrType::kU8 ? "noise_slabs_u8" : "noise_slabs_u16", std::move(v), true});
    }
    test::LayeredParams p;
    p.dims = {160, 140, 20};
    vols.push_back({"layered", test::makeLayered(p), false});
    for (const Vol& c : vols) {
        SCOPED_TRACE(c.name);
        BuildOptions tree = withBricks(true);
        tree.earlyBricks = false;
        BuildStats early, full;
        auto a = buildQuadStack(c.v.view(), withBricks(true), &early);
        auto b = buildQuadStack(c.v.view(), tree, &full);
        ASSERT_TRUE(a && b);
        EXPECT_EQ(early.earlyBricks, c.early);
        EXPECT_FALSE(full.earlyBricks);
        if (c.early) {
            // Here the tree keeps the bottom and top slabs at the root over four brick
            // leaves (each cutting the middle slab out): larger than one leaf for all.
            EXPECT_LT(a->coreBytes(), b->coreBytes());
        } else {
            EXPECT_EQ(serialize(*a).value(), serialize(*b).value());
        }
        EXPECT_EQ(early.totalBytes, a->coreBytes());
        EXPECT_EQ(early.bricks, a->brickCount());
        if (c.early) {
            EXPECT_EQ(a->nodeCount(), 1u);
            EXPECT_GE(a->brickCount(), 2u) << "the middle slab is cut out";
        }
        expectExact(*a, c.v);
    }
}

TEST(BrickLeaves, LayeredVolumesStayFormat10ByteForByte) {
    test::LayeredParams p;
    p.dims = {61, 43, 30};
    const Volume v = test::makeLayered(p);
    auto on = buildQuadStack(v.view(), withBricks(true));
    auto off = buildQuadStack(v.view(), withBricks(false));
    ASSERT_TRUE(on && off);
    EXPECT_EQ(on->brickCount(), 0u);
    EXPECT_EQ(serialize(*on).value(), serialize(*off).value());
}

// Damage that the structural and full checks must catch, on a file with bricks.
TEST(BrickLeaves, ChecksCatchDamage) {
    const Volume v = mixedVolume(AttrType::kU8);
    QuadStack q = buildQuadStack(v.view(), withBricks(true)).value();
    const auto& s = q.sections();
    auto rebuilt = [&](auto patch) {
        std::vector<layout::Node> nodes(s.nodes.begin(), s.nodes.end());
        std::vector<layout::Interval> iv(s.intervals.begin(), s.intervals.end());
        std::vector<layout::HeightfieldRecord> hf(s.heightfields.begin(), s.heightfields.end());
        std::vector<uint8_t> hd(s.heightfieldData.begin(), s.heightfieldData.end());
        std::vector<uint32_t> pal(s.palette.begin(), s.palette.end());
        std::vector<layout::BrickRecord> br(s.bricks.begin(), s.bricks.end());
        std::vector<uint8_t> bd(s.brickData.begin(), s.brickData.end());
        patch(iv, br, bd);
        QuadStack out = QuadStack::fromArrays(q.desc(), nodes, iv, hf, hd, pal);
        out.setBricks(br, bd);
        return out;
    };
    uint32_t bi = 0;
    while (!layout::isBrickAttr(s.intervals[bi].attr)) ++bi;
    const uint32_t k = s.intervals[bi].attr - layout::kBrickAttr;
    using IV = std::vector<layout::Interval>;
    using BR = std::vector<layout::BrickRecord>;
    using BD = std::vector<uint8_t>;
    EXPECT_EQ(validateStructure(rebuilt([&](IV& iv, BR& br, BD&) { iv[bi].attr = layout::kBrickAttr + uint32_t(br.size() - 1); })).code(),
              ErrorCode::kCorrupt);
    EXPECT_EQ(validateStructure(rebuilt([&](IV&, BR& br, BD&) { br[k].z0 = v.dims().d; })).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(validateStructure(rebuilt([&](IV&, BR& br, BD& bd) { bd[br[k].offset + 9] = 3; })).code(), ErrorCode::kCorrupt)
        << "a payload Layout that does not exist";
    EXPECT_EQ(validateStructure(rebuilt([&](IV&, BR& br, BD&) { br.back().offset += 8; })).code(), ErrorCode::kCorrupt);
    // A brick that starts one voxel higher: structurally sound, but a column reaches below it.
    const QuadStack high = rebuilt([&](IV&, BR& br, BD&) {
        if (br[k].z0 + br[k].depth < v.dims().d) ++br[k].z0;
        else --br[k].depth, ++br[k].z0;
    });
    ASSERT_TRUE(validateStructure(high));
    EXPECT_EQ(validateInvariant(high).code(), ErrorCode::kInvariantViolation);
    // Queries stay in bounds on it (the voxel outside gives the nodata value, 0).
    auto back = high.decode(1);
    ASSERT_TRUE(back);
    // Without the brick sections, a brick interval is outside an empty directory.
    QuadStack none = rebuilt([](IV&, BR&, BD&) {});
    none.setBricks({}, {});
    EXPECT_EQ(validateStructure(none).code(), ErrorCode::kCorrupt);
}

// Unit surfaces read a brick interval voxel by voxel: the extent equals the columns'.
TEST(BrickLeaves, SurfacesAndTheCpuRayCasterReadBricks) {
    const Volume v = mixedVolume(AttrType::kU8);
    const QuadStack q = buildQuadStack(v.view(), withBricks(true)).value();
    ASSERT_GT(q.brickCount(), 0u);
    const Dims d = v.dims();
    for (const uint32_t value : {v.view().at(0), v.view().at(uint64_t(10) * d.h * d.w + 5 * d.w + 7), uint32_t(17)}) {
        auto ext = unitExtent(q, value, Occurrence::kEnvelope);
        ASSERT_TRUE(ext) << ext.status().toString();
        std::vector<ColumnRun> runs;
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                ASSERT_TRUE(q.column(x, y, runs));
                uint32_t n = 0, lo = 0, hi = 0;
                for (const ColumnRun& r : runs)
                    if (r.value == value) {
                        if (!n) lo = r.bottom;
                        hi = r.top, ++n;
                    }
                const uint64_t i = ext->index(x, y);
                ASSERT_EQ(ext->runs[i], n) << x << "," << y << " value " << value;
                if (n) {
                    ASSERT_EQ(ext->bottom[i], lo);
                    ASSERT_EQ(ext->top[i], hi);
                }
            }
    }
    RenderSettings rs;
    rs.width = 32, rs.height = 24;
    rs.camera = standardView(q.dims(), 0).value();
    EXPECT_TRUE(renderQuadStack(q, rs)) << "the CPU ray caster renders bricks";
}

}  // namespace
}  // namespace qs
