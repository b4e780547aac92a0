// Min–max mipmaps: every texel equals a brute-force min and max over its footprint, on
// any heightfield size; the section survives a file round trip, is built on load when
// absent, and hostile sections are rejected.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

using Param = std::tuple<int, uint32_t>;  // volume, first level

Volume volumeFor(int i) {
    switch (i) {
        case 0: return test::makeLayered({});
        case 1: return test::makeLayered({{37, 29, 24}, AttrType::kU8, 6, 5, true, true, true, 11});
        case 2: return test::makeLayered({{1, 45, 20}, AttrType::kU16, 5, 4, true, true, true, 4});
        case 3: return test::makeLayered({{63, 2, 300}, AttrType::kU16, 9, 8, true, true, true, 6});
        default: return test::makeNoise({13, 11, 7}, AttrType::kU8, 3, 2);
    }
}

class MipmapTest : public ::testing::TestWithParam<Param> {};

TEST_P(MipmapTest, TexelsAreTheMinMaxOfTheirFootprint) {
    const auto [vi, first] = GetParam();
    const Volume v = volumeFor(vi);
    QuadStack q = buildQuadStack(v.view()).value();
    MipmapOptions mo;
    mo.firstLevel = first;
    auto bytes = buildMipmaps(q, mo);
    ASSERT_TRUE(bytes) << bytes.status().toString();
    q.setMipmaps(std::move(bytes).value());
    auto view = MipmapView::open(q);
    ASSERT_TRUE(view) << view.status().toString();
    const auto& s = q.sections();
    const auto domains = heightfieldDomains(q);
    ASSERT_EQ(view->recordCount(), q.heightfieldCount());
    uint64_t texels = 0;
    for (uint32_t i = 0; i < view->recordCount(); ++i) {
        const auto& rec = s.heightfields[i];
        if (rec.codec == uint8_t(layout::HfCodec::kConstant)) {
            EXPECT_EQ(view->levelCount(i), 0u);
            continue;
        }
        const layout::Rect r = domains[i];
        std::vector<uint32_t> hf(r.area());
        ASSERT_TRUE(decodeHeightfield(rec, s.heightfieldData.data() + rec.offset, s.heightfields[i + 1].offset - rec.offset,
                                      r.w, r.h, hf));
        ASSERT_GT(view->levelCount(i), 0u);
        for (uint32_t k = 0; k < view->levelCount(i); ++k) {
            const MipmapView::Level lv = view->level(i, k);
            const uint64_t f = uint64_t(1) << lv.log2Footprint;
            EXPECT_EQ(lv.width, (r.w + f - 1) / f);
            EXPECT_EQ(lv.height, (r.h + f - 1) / f);
            for (uint32_t ty = 0; ty < lv.height; ++ty)
                for (uint32_t tx = 0; tx < lv.width; ++tx) {
                    MinMax want{UINT32_MAX, 0};
                    for (uint64_t y = ty * f; y < std::min<uint64_t>((ty + 1) * f, r.h); ++y)
                        for (uint64_t x = tx * f; x < std::min<uint64_t>((tx + 1) * f, r.w); ++x) {
                            want.min = std::min(want.min, hf[y * r.w + x]);
                            want.max = std::max(want.max, hf[y * r.w + x]);
                        }
                    ASSERT_EQ(view->texel(i, k, tx, ty), want)
                        << "record " << i << " level " << lv.log2Footprint << " texel " << tx << "," << ty;
                    ++texels;
                }
        }
        const MipmapView::Level top = view->level(i, view->levelCount(i) - 1);
        EXPECT_EQ(top.width, 1u);
        EXPECT_EQ(top.height, 1u);
        EXPECT_EQ(view->firstLevel(i), std::min(first, top.log2Footprint));
    }
    EXPECT_TRUE(verifyMipmaps(q));
    RecordProperty("texels", int(texels));
}

INSTANTIATE_TEST_SUITE_P(Volumes, MipmapTest, ::testing::Combine(::testing::Range(0, 5), ::testing::Values(0u, 1u, 2u, 3u)));

// The example of format-spec/mipmaps.md: one 5 × 3 heightfield (the top of the lower of two
// layers), first level 1.
TEST(Mipmap, GoldenSection) {
    const uint32_t heights[3][5] = {{10, 12, 11, 15, 20}, {11, 13, 14, 16, 22}, {9, 10, 18, 17, 30}};
    Volume v = Volume::create({{5, 3, 40}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < 3; ++y)
        for (uint32_t x = 0; x < 5; ++x)
            for (uint32_t z = 0; z < 40; ++z) v.set(x, y, z, z < heights[y][x] ? 1 : 2);
    QuadStack q = buildQuadStack(v.view()).value();
    ASSERT_EQ(q.heightfieldCount(), 1u);
    MipmapOptions mo;
    mo.firstLevel = 1;
    const std::vector<uint8_t> bytes = buildMipmaps(q, mo).value();
    const uint32_t golden[] = {0x00000001, 0x00000001, 0x00000000, 0x00000000, 0x00000008, 0x00010103,
                               0x00000009, 0x00000000, 0x0000000B, 0x0000000E, 0x0000000F, 0x07020401,
                               0x01000D0B, 0x15150908, 0x150B0900, 0x00001500};
    ASSERT_EQ(bytes.size(), sizeof golden);
    for (size_t i = 0; i < std::size(golden); ++i) {
        uint32_t w;
        std::memcpy(&w, bytes.data() + 4 * i, 4);
        EXPECT_EQ(w, golden[i]) << "word " << i;
    }
    q.setMipmaps(bytes);
    auto view = MipmapView::open(q);
    ASSERT_TRUE(view);
    EXPECT_EQ(view->texel(0, 0, 2, 0), (MinMax{20, 22}));
    EXPECT_EQ(view->texel(0, 2, 0, 0), (MinMax{9, 30}));
}

TEST(Mipmap, FileRoundTripAndBuildOnLoad) {
    const Volume v = test::makeLayered({{40, 23, 31}, AttrType::kU16, 6, 5, true, true, true, 2});
    QuadStack q = buildQuadStack(v.view()).value();
    ASSERT_TRUE(ensureMipmaps(q));
    const std::vector<uint8_t> mips(q.sections().mipmaps.begin(), q.sections().mipmaps.end());
    const std::string path = ::testing::TempDir() + "/mips.qs";
    ASSERT_TRUE(writeFile(q, path));
    auto r = readFile(path);
    ASSERT_TRUE(r) << r.status().toString();
    EXPECT_TRUE(std::equal(mips.begin(), mips.end(), r->sections().mipmaps.begin(), r->sections().mipmaps.end()));
    EXPECT_TRUE(MipmapView::open(*r));
    // Written without them: the reader builds the same section on load.
    WriteOptions wo;
    wo.writeMipmaps = false;
    auto bare = readMemory(serialize(q, wo).value());
    ASSERT_TRUE(bare);
    EXPECT_TRUE(bare->sections().mipmaps.empty());
    EXPECT_EQ(MipmapView::open(*bare).status().code(), ErrorCode::kNotFound);
    ASSERT_TRUE(ensureMipmaps(*bare));
    EXPECT_TRUE(std::equal(mips.begin(), mips.end(), bare->sections().mipmaps.begin(), bare->sections().mipmaps.end()));
}

TEST(Mipmap, HostileSectionsAreRejected) {
    const Volume v = test::makeLayered({{37, 29, 24}, AttrType::kU8, 6, 5, true, true, true, 11});
    QuadStack q = buildQuadStack(v.view()).value();
    ASSERT_TRUE(ensureMipmaps(q));
    const std::vector<uint8_t> good(q.sections().mipmaps.begin(), q.sections().mipmaps.end());
    for (size_t n = 0; n < good.size(); ++n) {
        QuadStack t = q;
        t.setMipmaps(std::vector<uint8_t>(good.begin(), good.begin() + n));
        EXPECT_FALSE(MipmapView::open(t)) << "prefix of " << n << " bytes accepted";
    }
    std::mt19937_64 rng(7);
    int caught = 0;
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<uint8_t> bad = good;
        const uint64_t bit = rng() % (bad.size() * 8);
        bad[bit / 8] ^= uint8_t(1u << (bit % 8));
        QuadStack t = q;
        t.setMipmaps(bad);
        // Either the layout check or the content check notices every single flip.
        caught += !MipmapView::open(t) || !verifyMipmaps(t);
    }
    EXPECT_EQ(caught, 200);
}

}  // namespace
}  // namespace qs
