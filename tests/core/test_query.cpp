// Queries against the dense volume: point samples, columns, boxes; and the SBR itself.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

TEST(Query, EveryVoxelOfSmallVolumes) {
    for (AttrType t : {AttrType::kU8, AttrType::kU16, AttrType::kU32}) {
        for (uint64_t seed = 1; seed <= 6; ++seed) {
            test::LayeredParams p;
            p.dims = {uint32_t(9 + seed * 3), uint32_t(5 + seed * 4), 23};
            p.type = t;
            p.seed = seed;
            const Volume v = test::makeLayered(p);
            const QuadStack q = buildQuadStack(v.view()).value();
            for (uint32_t z = 0; z < p.dims.d; ++z)
                for (uint32_t y = 0; y < p.dims.h; ++y)
                    for (uint32_t x = 0; x < p.dims.w; ++x)
                        ASSERT_EQ(q.sampleUnchecked(x, y, z), v.at(x, y, z)) << x << "," << y << "," << z;
        }
    }
}

TEST(Query, MillionRandomVoxelsOfPaperSizedVolume) {
    test::LayeredParams p;
    p.dims = {256, 256, 128};
    p.layers = 10;
    p.materials = 10;
    const Volume v = test::makeLayered(p);
    const QuadStack q = buildQuadStack(v.view()).value();
    std::mt19937_64 rng(4);
    for (int i = 0; i < 1000000; ++i) {
        const uint32_t x = rng() % 256, y = rng() % 256, z = rng() % 128;
        ASSERT_EQ(q.sampleUnchecked(x, y, z), v.at(x, y, z)) << x << "," << y << "," << z;
    }
}

// The point query decides intervals from the least and greatest height of their
// heightfields (QuadStack::heightBounds): built by decoding, or read from the MIPS
// section's 1 × 1 level when the QuadStack has mipmaps. Either way every voxel is the
// dense volume's, for every heightfield codec.
TEST(Query, HeightBoundsFromDecodingOrMipmapsGiveTheSameVoxels) {
    for (CodecChoice codec : {CodecChoice::kAuto, CodecChoice::kRaw, CodecChoice::kBlock, CodecChoice::kRice}) {
        for (uint64_t seed = 1; seed <= 3; ++seed) {
            test::LayeredParams p;
            p.dims = {uint32_t(20 + seed * 7), uint32_t(17 + seed * 5), 40};
            p.layers = 6;
            p.seed = seed;
            const Volume v = test::makeLayered(p);
            BuildOptions o;
            o.heightfields.codec = codec;
            const QuadStack decoded = buildQuadStack(v.view(), o).value();
            QuadStack withMips = buildQuadStack(v.view(), o).value();
            withMips.setMipmaps(buildMipmaps(withMips).value());
            ASSERT_FALSE(withMips.sections().mipmaps.empty());
            // and read back from a file's bytes (the MIPS section parsed, not built here)
            const std::vector<uint8_t> bytes = serialize(withMips).value();
            const QuadStack read = readMemory(bytes).value();
            ASSERT_FALSE(read.sections().mipmaps.empty());
            // 24 bytes a record, and the 16 × 16 tiles of the fields decoded for want of mipmaps.
            EXPECT_GE(decoded.queryIndexBytes(), 24 * decoded.heightfieldCount());
            EXPECT_EQ(read.queryIndexBytes(), 24 * read.heightfieldCount());
            const QuadStack copy = decoded;  // shares the bounds, built at its first query
            for (uint32_t z = 0; z < p.dims.d; ++z)
                for (uint32_t y = 0; y < p.dims.h; ++y)
                    for (uint32_t x = 0; x < p.dims.w; ++x) {
                        ASSERT_EQ(copy.sampleUnchecked(x, y, z), v.at(x, y, z)) << x << "," << y << "," << z;
                        ASSERT_EQ(decoded.sampleUnchecked(x, y, z), v.at(x, y, z));
                        ASSERT_EQ(withMips.sampleUnchecked(x, y, z), v.at(x, y, z));
                        ASSERT_EQ(read.sampleUnchecked(x, y, z), v.at(x, y, z));
                    }
        }
    }
}

// Where the whole-field bounds leave an interval undecided, the texel of the finest MIPS
// level over the column decides it if it can, or without mipmaps the 16 × 16 tile made
// while decoding the field (QuadStack::heightBounds, words 2..5): every
// finest level from the heights themselves to 16 × 16 footprints, texel values of 1, 2 and
// 4 bytes (height ranges below 2^8, 2^16 and above), on the mapped file's section and
// after the mipmaps are replaced or removed; every voxel and every column is the dense
// volume's.
TEST(Query, MipmapTexelsDecideIntervalsExactly) {
    struct Case {
        Dims dims;
        uint32_t layers;
    };
    std::set<uint32_t> valueBytesSeen;
    for (const Case c : {Case{{45, 38, 40}, 6}, Case{{21, 19, 700}, 8}, Case{{5, 4, 70000}, 5}, Case{{4, 4, 140000}, 0}}) {
        test::LayeredParams p;
        p.dims = c.dims;
        p.layers = c.layers;
        p.seed = c.dims.d;
        Volume v = c.layers ? test::makeLayered(p) : Volume::create({c.dims, AttrType::kU8, std::nullopt}).value();
        if (!c.layers) {
            // One top that spans more than 2^16 over four columns: texel values of 4 bytes.
            for (uint32_t y = 0; y < 4; ++y)
                for (uint32_t x = 0; x < 4; ++x)
                    for (uint32_t z = 0; z < c.dims.d; ++z)
                        v.data()[(uint64_t(z) * 4 + y) * 4 + x] = z < 1000 + 30000 * x + 7 * y ? 1 : 2;
        }
        BuildOptions o;
        o.heightfields.codec = CodecChoice::kBlock;
        for (uint32_t first : {0u, 1u, 2u, 4u}) {
            QuadStack q = buildQuadStack(v.view(), o).value();
            MipmapOptions mo;
            mo.firstLevel = first;
            q.setMipmaps(buildMipmaps(q, mo).value());
            const std::vector<uint8_t> bytes = serialize(q).value();
            const QuadStack read = readMemory(bytes).value();
            {
                const MipmapView m = MipmapView::open(read).value();
                for (uint32_t r = 0; r < m.recordCount(); ++r)
                    if (m.levelCount(r) > 1) valueBytesSeen.insert(m.valueBytes(r));
            }
            std::mt19937_64 rng(first + c.dims.d);
            const uint64_t samples = std::min<uint64_t>(v.dims().voxels(), 200000);
            for (uint64_t i = 0; i < samples; ++i) {
                const uint32_t x = uint32_t(rng() % c.dims.w), y = uint32_t(rng() % c.dims.h),
                               z = uint32_t(rng() % c.dims.d);
                ASSERT_EQ(read.sampleUnchecked(x, y, z), v.at(x, y, z)) << first << ": " << x << "," << y << "," << z;
                ASSERT_EQ(q.sampleUnchecked(x, y, z), v.at(x, y, z));
            }
            // Around every boundary of every column, where a texel bound off by one would show.
            for (uint32_t y = 0; y < c.dims.h; ++y)
                for (uint32_t x = 0; x < c.dims.w; ++x)
                    for (uint32_t z = 1; z < c.dims.d; ++z) {
                        if (v.at(x, y, z) == v.at(x, y, z - 1)) continue;
                        for (uint32_t k = z > 2 ? z - 2 : 0; k < std::min(c.dims.d, z + 2); ++k)
                            ASSERT_EQ(read.sampleUnchecked(x, y, k), v.at(x, y, k)) << first << ": " << x << "," << y << "," << k;
                    }
            std::vector<ColumnRun> a, b;
            for (uint32_t y = 0; y < c.dims.h; y += 3)
                for (uint32_t x = 0; x < c.dims.w; x += 2) {
                    ASSERT_TRUE(read.column(x, y, a));
                    ASSERT_TRUE(q.column(x, y, b));
                    ASSERT_EQ(a, b);
                    uint32_t bottom = 0;
                    for (const ColumnRun& r : a) {
                        ASSERT_EQ(r.bottom, bottom);
                        for (uint32_t z = r.bottom; z < r.top; z += 7) ASSERT_EQ(r.value, v.at(x, y, z));
                        bottom = r.top;
                    }
                    ASSERT_EQ(bottom, c.dims.d);
                }
            // Mipmaps replaced by another level, then removed: the hints follow.
            MipmapOptions other;
            other.firstLevel = first ? 0 : 3;
            q.setMipmaps(buildMipmaps(q, other).value());
            for (uint64_t i = 0; i < 20000; ++i) {
                const uint32_t x = uint32_t(rng() % c.dims.w), y = uint32_t(rng() % c.dims.h),
                               z = uint32_t(rng() % c.dims.d);
                ASSERT_EQ(q.sampleUnchecked(x, y, z), v.at(x, y, z));
            }
            // Without mipmaps: the tiles made while decoding, swept around every boundary too.
            q.setMipmaps({});
            if (std::max(c.dims.w, c.dims.h) > 16 && q.heightfieldCount())
                EXPECT_GT(q.queryIndexBytes(), 24 * q.heightfieldCount());  // tiles were made
            for (uint64_t i = 0; i < 20000; ++i) {
                const uint32_t x = uint32_t(rng() % c.dims.w), y = uint32_t(rng() % c.dims.h),
                               z = uint32_t(rng() % c.dims.d);
                ASSERT_EQ(q.sampleUnchecked(x, y, z), v.at(x, y, z));
            }
            if (first == 0)
                for (uint32_t y = 0; y < c.dims.h; ++y)
                    for (uint32_t x = 0; x < c.dims.w; ++x)
                        for (uint32_t z = 1; z < c.dims.d; ++z) {
                            if (v.at(x, y, z) == v.at(x, y, z - 1)) continue;
                            for (uint32_t k = z > 2 ? z - 2 : 0; k < std::min(c.dims.d, z + 2); ++k)
                                ASSERT_EQ(q.sampleUnchecked(x, y, k), v.at(x, y, k)) << x << "," << y << "," << k;
                        }
        }
    }
    EXPECT_EQ(valueBytesSeen, (std::set<uint32_t>{1, 2, 4}));
}

TEST(Query, ColumnsEqualDenseColumns) {
    const Volume v = test::makeManyRuns({31, 17, 90}, AttrType::kU16, 8);
    const QuadStack q = buildQuadStack(v.view()).value();
    const Sbr sbr = buildSbr(v.view()).value();
    std::vector<ColumnRun> runs;
    for (uint32_t y = 0; y < 17; ++y)
        for (uint32_t x = 0; x < 31; ++x) {
            ASSERT_TRUE(q.column(x, y, runs));
            const auto a = sbr.attrs(sbr.columnIndex(x, y));
            const auto t = sbr.tops(sbr.columnIndex(x, y));
            ASSERT_EQ(runs.size(), a.size());
            uint32_t bottom = 0;
            for (size_t i = 0; i < runs.size(); ++i) {
                EXPECT_EQ(runs[i].value, a[i]);
                EXPECT_EQ(runs[i].bottom, bottom);
                EXPECT_EQ(runs[i].top, t[i]);
                bottom = t[i];
            }
        }
}

TEST(Query, ColumnRangeClips) {
    const Volume v = test::makeLayered({});
    const QuadStack q = buildQuadStack(v.view()).value();
    std::vector<ColumnRun> runs;
    q.columnRange(5, 6, 7, 19, runs);
    ASSERT_FALSE(runs.empty());
    EXPECT_EQ(runs.front().bottom, 7u);
    EXPECT_EQ(runs.back().top, 19u);
    for (const auto& r : runs)
        for (uint32_t z = r.bottom; z < r.top; ++z) EXPECT_EQ(r.value, v.at(5, 6, z));
}

TEST(Query, BoxesEqualDenseSubvolumes) {
    const Volume v = test::makeLayered({.dims = {45, 38, 27}, .type = AttrType::kU16});
    const QuadStack q = buildQuadStack(v.view()).value();
    std::mt19937 rng(3);
    for (int i = 0; i < 50; ++i) {
        Box b;
        b.x0 = rng() % 45, b.y0 = rng() % 38, b.z0 = rng() % 27;
        b.x1 = b.x0 + 1 + rng() % (45 - b.x0), b.y1 = b.y0 + 1 + rng() % (38 - b.y0), b.z1 = b.z0 + 1 + rng() % (27 - b.z0);
        const Volume sub = q.decodeBox(b, 1 + i % 2).value();
        for (uint32_t z = b.z0; z < b.z1; ++z)
            for (uint32_t y = b.y0; y < b.y1; ++y)
                for (uint32_t x = b.x0; x < b.x1; ++x)
                    ASSERT_EQ(sub.at(x - b.x0, y - b.y0, z - b.z0), v.at(x, y, z));
    }
}

TEST(Query, OutOfRangeIsAnError) {
    const QuadStack q = buildQuadStack(test::makeLayered({}).view()).value();
    EXPECT_EQ(q.sample(32, 0, 0).status().code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(q.sample(0, 0, 32).status().code(), ErrorCode::kOutOfRange);
    std::vector<ColumnRun> runs;
    EXPECT_EQ(q.column(0, 99, runs).code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(q.decodeBox({0, 0, 0, 33, 1, 1}).status().code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(q.decodeBox({3, 0, 0, 3, 1, 1}).status().code(), ErrorCode::kOutOfRange);
}

TEST(Sbr, StreamingEqualsWholeVolume) {
    const Volume v = test::makeManyRuns({23, 19, 57}, AttrType::kU32, 2);
    const Sbr whole = buildSbr(v.view()).value();
    for (uint32_t slab : {1u, 2u, 7u, 57u}) {
        SbrBuilder b(v.desc(), SbrOptions{slab % 2 + 1});
        const uint64_t plane = v.dims().columns() * 4;
        for (uint32_t z = 0; z < 57; z += slab)
            ASSERT_TRUE(b.addSlab(v.data() + plane * z, std::min(slab, 57 - z)));
        const Sbr s = b.finish().value();
        EXPECT_EQ(s.columnStarts(), whole.columnStarts());
        EXPECT_EQ(s.attrArray(), whole.attrArray());
        EXPECT_EQ(s.topArray(), whole.topArray());
    }
    EXPECT_FALSE(firstDifference(v.view(), whole.decode()->view()).has_value());
    for (uint32_t z = 0; z < 57; ++z) EXPECT_EQ(whole.sample(4, 5, z), v.at(4, 5, z));
}

TEST(Sbr, FeedingErrors) {
    const Volume v = test::makeLayered({});
    SbrBuilder b(v.desc());
    EXPECT_FALSE(b.finish());  // nothing fed
    SbrBuilder c(v.desc());
    const uint64_t plane = v.dims().columns();
    ASSERT_TRUE(c.addSlab(v.data(), 30));
    EXPECT_EQ(c.addSlab(v.data() + plane * 30, 3).code(), ErrorCode::kInvalidArgument);  // beyond d
}

TEST(Volume, DimsChecks) {
    EXPECT_EQ(checkDims({0, 1, 1}, AttrType::kU8).code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(checkDims({0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu}, AttrType::kU8).code(), ErrorCode::kDimsOverflow);
    EXPECT_TRUE(checkDims({65536, 65536, 1024}, AttrType::kU8));  // 2^42 voxels: fine as dims
    EXPECT_FALSE(Volume::fromBytes({{2, 2, 2}, AttrType::kU16, std::nullopt}, "abc", 3));
}

}  // namespace
}  // namespace qs
