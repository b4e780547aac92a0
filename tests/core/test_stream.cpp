// Streaming decode (tile decoder, bands, SBR extraction, the in-memory limit) and the
// tiled build (same bytes whatever the workers, every voxel, ordinary file).
#include <gtest/gtest.h>

#include <random>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

Volume sampleDecode(const QuadStack& q, const Box& b) {
    VolumeDesc d = q.desc();
    d.dims = b.dims();
    Volume v = Volume::create(d).value();
    uint64_t i = 0;
    for (uint32_t z = b.z0; z < b.z1; ++z)
        for (uint32_t y = b.y0; y < b.y1; ++y)
            for (uint32_t x = b.x0; x < b.x1; ++x) v.set(i++, q.sampleUnchecked(x, y, z));
    return v;
}

TEST(StreamDecode, TiledDecodeEqualsSamplesOnEveryType) {
    for (AttrType t : {AttrType::kU8, AttrType::kU16, AttrType::kU32}) {
        test::LayeredParams p;
        p.dims = {300, 77, 41};  // several tiles across, a partial tile at both edges
        p.type = t;
        p.seed = 3;
        const Volume v = test::makeLayered(p);
        const QuadStack q = buildQuadStack(v.view()).value();
        const Volume whole = q.decode(2).value();
        EXPECT_FALSE(firstDifference(v.view(), whole.view()).has_value()) << attrTypeName(t);
        std::mt19937_64 rng(7);
        for (int i = 0; i < 20; ++i) {
            Box b;
            b.x0 = rng() % 300, b.x1 = b.x0 + 1 + rng() % (300 - b.x0);
            b.y0 = rng() % 77, b.y1 = b.y0 + 1 + rng() % (77 - b.y0);
            b.z0 = rng() % 41, b.z1 = b.z0 + 1 + rng() % (41 - b.z0);
            const Volume got = q.decodeBox(b, 1 + i % 2).value();
            const Volume want = sampleDecode(q, b);
            ASSERT_FALSE(firstDifference(got.view(), want.view()).has_value()) << "box " << i;
        }
    }
}

TEST(StreamDecode, ManyRunsAndNoiseAndConstant) {
    for (const Volume& v : {test::makeManyRuns({70, 40, 90}, AttrType::kU16, 5),
                            test::makeNoise({33, 35, 17}, AttrType::kU8, 4, 2),
                            test::makeConstant({140, 3, 5}, AttrType::kU32, 77)}) {
        BuildOptions o;
        o.heightfields.codec = CodecChoice::kRaw;  // raw16/raw32 paths of the tile decoder
        for (bool raw : {false, true}) {
            const QuadStack q = buildQuadStack(v.view(), raw ? o : BuildOptions{}).value();
            const Volume back = q.decode().value();
            ASSERT_FALSE(firstDifference(v.view(), back.view()).has_value());
        }
    }
}

TEST(StreamDecode, BandsCoverTheBoxInOrder) {
    const Volume v = test::makeLayered({.dims = {90, 130, 33}});
    const QuadStack q = buildQuadStack(v.view()).value();
    const Box box{5, 3, 2, 90, 129, 31};
    const Volume want = q.decodeBox(box).value();
    StreamDecodeOptions so;
    so.bandBytes = 1;  // one row per band
    std::vector<std::pair<uint64_t, uint64_t>> calls;
    so.progress = [&](uint64_t d, uint64_t t) { calls.emplace_back(d, t); };
    uint32_t nextY = box.y0;
    const uint64_t rowBytes = uint64_t(box.x1 - box.x0);
    Status s = decodeBands(q, box, so, [&](const Box& band, const void* data) {
        EXPECT_EQ(band.y0, nextY);
        nextY = band.y1;
        const auto* b = static_cast<const uint8_t*>(data);
        const uint32_t rows = band.y1 - band.y0;
        for (uint32_t z = 0; z < box.z1 - box.z0; ++z)
            for (uint32_t r = 0; r < rows; ++r)
                for (uint32_t x = 0; x < rowBytes; ++x)
                    if (b[(uint64_t(z) * rows + r) * rowBytes + x] != want.at(x, band.y0 - box.y0 + r, z))
                        return Status(ErrorCode::kCorrupt, "mismatch");
        return Status::ok();
    });
    ASSERT_TRUE(s) << s.message();
    EXPECT_EQ(nextY, box.y1);
    ASSERT_FALSE(calls.empty());
    EXPECT_EQ(calls.back().first, box.dims().voxels());
    // A sink error stops the decode and is returned.
    Status e = decodeBands(q, box, so, [](const Box&, const void*) { return Status(ErrorCode::kIoError, "disk full"); });
    EXPECT_EQ(e.code(), ErrorCode::kIoError);
}

TEST(StreamDecode, InMemoryDecodeRefusesAboveTheLimit) {
    const Volume v = test::makeConstant({64, 64, 64}, AttrType::kU16, 3);
    const QuadStack q = buildQuadStack(v.view()).value();
    auto r = decodeChecked(q, {0, 0, 0, 64, 64, 64}, 1000);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(r.status().message().find("524288 bytes"), std::string::npos) << r.status().message();
    EXPECT_TRUE(decodeChecked(q, {0, 0, 0, 64, 64, 64}, 524288));
    // A tiny tree that declares 2048 x 2048 x 1024 (4 GiB): refused before any allocation.
    const QuadStack big = QuadStack::fromArrays({{2048, 2048, 1024}, AttrType::kU8, std::nullopt},
                                                {{0, 0}, {0, 1}}, {{0, layout::kInlineTop | 1024}},
                                                {{0, 0, 0, 0, 0, 0}}, {}, {7});
    auto d = big.decode();
    ASSERT_FALSE(d);
    EXPECT_EQ(d.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(d.status().message().find("4294967296"), std::string::npos) << d.status().message();
}

TEST(StreamDecode, ExtractSbrEqualsTheBuiltSbr) {
    const Volume v = test::makeLayered({.dims = {260, 70, 40}, .type = AttrType::kU16});
    const QuadStack q = buildQuadStack(v.view()).value();
    const Sbr want = buildSbr(v.view()).value();
    const Sbr got = extractSbr(q, 2).value();
    EXPECT_EQ(got.columnStarts(), want.columnStarts());
    EXPECT_EQ(got.attrArray(), want.attrArray());
    EXPECT_EQ(got.topArray(), want.topArray());
}

TEST(TiledBuild, GridIsTheNodesAtOneDepth) {
    const TileGrid g = tileGrid({1024, 512, 10}, 256).value();
    EXPECT_EQ(g.depth, 2u);
    EXPECT_EQ(g.upperNodes, 5u);
    ASSERT_EQ(g.tiles.size(), 16u);
    for (const auto& r : g.tiles) EXPECT_TRUE(r.w == 256 && r.h == 128);
    EXPECT_EQ(tileGrid({100, 100, 1}, 256)->depth, 0u);
    EXPECT_FALSE(tileGrid({100, 100, 1}, 100));
    EXPECT_FALSE(tileGrid({100, 100, 1}, 8));
}

Expected<QuadStack> tiled(const Volume& v, uint32_t tile, unsigned workers, unsigned threads) {
    TiledBuildOptions o;
    o.tile = tile;
    o.workers = workers;
    o.build.threads = threads;
    const Dims d = v.dims();
    const size_t b = attrBytes(v.type());
    return buildTiled(v.desc(), [&](const layout::Rect& r, void* out) {
        auto* o8 = static_cast<uint8_t*>(out);
        for (uint32_t z = 0; z < d.d; ++z)
            for (uint32_t y = 0; y < r.h; ++y)
                std::memcpy(o8 + ((uint64_t(z) * r.h + y) * r.w) * b,
                            v.data() + ((uint64_t(z) * d.h + r.y0 + y) * d.w + r.x0) * b, r.w * b);
        return Status::ok();
    }, o);
}

TEST(TiledBuild, SameBytesWhateverTheWorkersAndEveryVoxel) {
    for (AttrType t : {AttrType::kU8, AttrType::kU32}) {
        test::LayeredParams p;
        p.dims = {150, 90, 37};  // uneven tiles (ceil halves)
        p.type = t;
        p.seed = 5;
        const Volume v = test::makeLayered(p);
        const QuadStack a = tiled(v, 32, 1, 1).value();
        const QuadStack b = tiled(v, 32, 3, 2).value();
        const auto ba = serialize(a).value(), bb = serialize(b).value();
        EXPECT_EQ(ba, bb);
        ASSERT_TRUE(validateStructure(a, uint64_t(1) << 31));
        ASSERT_TRUE(validateInvariant(a));
        const Volume back = a.decode().value();
        ASSERT_FALSE(firstDifference(v.view(), back.view()).has_value());
        // Through the file reader, with full validation.
        ReadOptions ro;
        ro.checkInvariant = true;
        auto bytes = std::make_shared<std::vector<uint8_t>>(ba);
        const QuadStack r = readMemory(*bytes, ro, nullptr, bytes).value();
        std::vector<ColumnRun> runs;
        ASSERT_TRUE(r.column(149, 89, runs));
        EXPECT_EQ(r.sampleUnchecked(149, 89, 36), v.at(149, 89, 36));
        // One tile is the ordinary build of the whole.
        const auto one = serialize(tiled(v, 256, 1, 1).value()).value();
        EXPECT_EQ(one, serialize(buildQuadStack(v.view()).value()).value());
    }
}

TEST(TiledBuild, AssemblerChecksItsTiles) {
    const Volume v = test::makeConstant({64, 64, 4}, AttrType::kU8, 1);
    const TileGrid g = tileGrid(v.dims(), 32).value();
    TileAssembler as(v.desc(), g);
    EXPECT_FALSE(as.finish());  // tiles missing
    TileAssembler bad(v.desc(), g);
    const Volume wrong = test::makeConstant({16, 32, 4}, AttrType::kU8, 1);
    for (uint64_t i = 0; i < 4; ++i) ASSERT_TRUE(bad.add(i, buildTile(wrong.view()).value()));
    auto r = bad.finish();
    ASSERT_FALSE(r);
    EXPECT_NE(r.status().message().find("tile 0"), std::string::npos) << r.status().message();
    EXPECT_FALSE(bad.add(9, {1}));
}

}  // namespace
}  // namespace qs
