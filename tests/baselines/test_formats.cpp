// The baseline file formats: the common header's checks and the payload validators of
// sbr / octree / block444 on hand-damaged files (the block codec itself: tests/codec).
#include <gtest/gtest.h>

#include <random>

#include "baseline_file.h"
#include "qs/convert/representation.h"
#include "qs/io.h"
#include "test_support.h"

namespace qs::convert {
namespace {

std::vector<uint8_t> fileOf(const std::string& name, const Volume& v) {
    auto rep = makeRepresentation(name).value();
    EXPECT_TRUE(rep->build(v.view()));
    return rep->serialize().value();
}

Status loadAs(const std::string& name, std::span<const uint8_t> bytes) {
    return makeRepresentation(name).value()->load(bytes);
}

// Writes `value` (little-endian, `size` bytes) at payload offset `at` and fixes the
// checksum, so that the payload validator is what must catch the damage.
std::vector<uint8_t> patched(std::vector<uint8_t> f, size_t at, uint64_t value, size_t size) {
    std::memcpy(f.data() + detail::kBaselineHeaderSize + at, &value, size);
    const uint64_t sum = checksum64(std::span(f).subspan(detail::kBaselineHeaderSize));
    std::memcpy(f.data() + 48, &sum, 8);
    return f;
}

Volume smallLayered() {
    test::LayeredParams p;
    p.dims = {13, 11, 10};
    return test::makeLayered(p);
}

TEST(BaselineFile, HeaderChecks) {
    const Volume v = smallLayered();
    const std::vector<uint8_t> f = fileOf("sbr", v);
    ASSERT_TRUE(loadAs("sbr", f));
    auto with = [&](size_t at, uint8_t value) {
        std::vector<uint8_t> g = f;
        g[at] = value;
        return g;
    };
    EXPECT_EQ(loadAs("sbr", with(1, 'X')).code(), ErrorCode::kBadMagic);
    EXPECT_EQ(loadAs("dense", f).code(), ErrorCode::kBadMagic);  // another kind
    EXPECT_EQ(loadAs("sbr", with(8, 2)).code(), ErrorCode::kUnsupportedVersion);
    EXPECT_TRUE(loadAs("sbr", with(10, 7))) << "a newer minor version is readable";
    EXPECT_EQ(loadAs("sbr", with(16, 3)).code(), ErrorCode::kCorrupt);   // Attr_Type
    EXPECT_EQ(loadAs("sbr", with(17, 2)).code(), ErrorCode::kCorrupt);   // reserved flag bit
    EXPECT_EQ(loadAs("sbr", with(60, 1)).code(), ErrorCode::kCorrupt);   // reserved
    EXPECT_EQ(loadAs("sbr", with(20, 0)).code(), ErrorCode::kCorrupt);   // width 0 (13 -> 0)
    EXPECT_EQ(loadAs("sbr", with(f.size() - 1, f.back() ^ 1)).code(), ErrorCode::kChecksumMismatch);
    std::vector<uint8_t> longer = f;
    longer.push_back(0);
    EXPECT_EQ(loadAs("sbr", longer).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("sbr", std::span(f.data(), f.size() - 1)).code(), ErrorCode::kTruncated);
}

TEST(BaselineFile, NodataIsKept) {
    Volume v = smallLayered();
    v.setNodata(0);
    for (std::string_view name : representationNames()) {
        if (name == "openvdb" || name == "quadstack") continue;
        auto rep = makeRepresentation(name).value();
        ASSERT_TRUE(rep->build(v.view()));
        auto back = makeRepresentation(name).value();
        ASSERT_TRUE(back->load(rep->serialize().value()));
        EXPECT_EQ(back->desc().nodata, std::optional<uint32_t>(0)) << name;
    }
}

TEST(BaselineFile, PayloadValidators) {
    const Volume v = smallLayered();
    // sbr: Column_Offsets[1] = 0 (not increasing); a top beyond d.
    const std::vector<uint8_t> sbr = fileOf("sbr", v);
    EXPECT_EQ(loadAs("sbr", patched(sbr, 16 + 4, 0, 4)).code(), ErrorCode::kCorrupt);
    // octree: a root word with tag 3; an inner root pointing past the nodes.
    const std::vector<uint8_t> oct = fileOf("octree", v);
    ASSERT_TRUE(loadAs("octree", oct));
    EXPECT_EQ(loadAs("octree", patched(oct, 4, 0xC0000000u, 4)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("octree", patched(oct, 4, 0x40000000u | 0x3FFFFFF8u, 4)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("octree", patched(oct, 0, 9, 1)).code(), ErrorCode::kCorrupt);  // Root_Shift
    // block444: an invalid header byte (min delta with k = 0), a wrong group offset.
    const std::vector<uint8_t> b444 = fileOf("block444", v);
    ASSERT_TRUE(loadAs("block444", b444));
    EXPECT_EQ(loadAs("block444", patched(b444, 16, 0x40, 1)).code(), ErrorCode::kCorrupt);
    const uint64_t blocks = 4 * 3 * 3;
    const size_t groupOffsets = (16 + blocks + 7) / 8 * 8;
    EXPECT_EQ(loadAs("block444", patched(b444, groupOffsets + 4, 0x00FFFFFF, 4)).code(), ErrorCode::kCorrupt);
    // gigavoxels: reserved byte set; Levels wrong; root tag 3; a brick index past the pool;
    // a root whose child tile is past the tiles.
    const std::vector<uint8_t> gv = fileOf("gigavoxels", v);
    ASSERT_TRUE(loadAs("gigavoxels", gv));
    EXPECT_EQ(loadAs("gigavoxels", patched(gv, 1, 1, 1)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("gigavoxels", patched(gv, 0, 7, 1)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("gigavoxels", patched(gv, 8, 0xC0000000u, 4)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("gigavoxels", patched(gv, 8, 0x40000000u | 0x3FFFFFF0u, 4)).code(), ErrorCode::kCorrupt);
    EXPECT_EQ(loadAs("gigavoxels", patched(gv, 8, 0x80000000u, 4)).code(), ErrorCode::kCorrupt);  // brick at the root
    // zstd: not a frame.
    const std::vector<uint8_t> z = fileOf("zstd", v);
    EXPECT_EQ(loadAs("zstd", patched(z, 0, 0, 4)).code(), ErrorCode::kCorrupt);
}

TEST(Octree, BricksOnlyWhereSmaller) {
    // One odd voxel in a constant 16³ volume: two child blocks of 32 bytes down to a 4³
    // brick of 1-bit elements beat one 8³ brick; 200-value noise is stored as bricks (one
    // byte per voxel plus the 8 words of the root block).
    Volume one = Volume::create({{16, 16, 16}, AttrType::kU8, std::nullopt}).value();
    one.set(5, 6, 7, 200);
    auto a = makeRepresentation("octree").value();
    ASSERT_TRUE(a->build(one.view()));
    EXPECT_LE(a->memoryBytes(), 32u + 8u + 4u * 32u);
    const Volume noise = test::makeNoise({16, 16, 16}, AttrType::kU8, 200, 3);
    auto b = makeRepresentation("octree").value();
    ASSERT_TRUE(b->build(noise.view()));
    EXPECT_LE(b->memoryBytes(), 32u + 4u * 200u + 32u + 16u * 16u * 16u);
}

TEST(GigaVoxels, NodeTilesAndBrickPool) {
    // A constant volume is the root alone: no tile, no brick (32 bytes of header).
    Volume c = Volume::create({{40, 20, 9}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t z = 0; z < 9; ++z)
        for (uint32_t y = 0; y < 20; ++y)
            for (uint32_t x = 0; x < 40; ++x) c.set(x, y, z, 3);
    auto a = makeRepresentation("gigavoxels").value();
    ASSERT_TRUE(a->build(c.view()));
    EXPECT_EQ(a->memoryBytes(), 32u);
    EXPECT_EQ(a->sample(39, 19, 8).value(), 3u);
    // One odd voxel in 16³: the root's tile (64 bytes) and one 8³ brick of u8 (512 bytes),
    // whatever the voxel's position in the brick; u16 doubles the brick.
    Volume one = Volume::create({{16, 16, 16}, AttrType::kU8, std::nullopt}).value();
    one.set(13, 2, 9, 200);
    auto b = makeRepresentation("gigavoxels").value();
    ASSERT_TRUE(b->build(one.view()));
    EXPECT_EQ(b->memoryBytes(), 32u + 64u + 512u);
    EXPECT_EQ(b->sample(13, 2, 9).value(), 200u);
    EXPECT_EQ(b->sample(12, 2, 9).value(), 0u);
    Volume one16 = Volume::create({{16, 16, 16}, AttrType::kU16, std::nullopt}).value();
    one16.set(0, 15, 15, 60000);
    auto d = makeRepresentation("gigavoxels").value();
    ASSERT_TRUE(d->build(one16.view()));
    EXPECT_EQ(d->memoryBytes(), 32u + 64u + 1024u);
    EXPECT_EQ(d->sample(0, 15, 15).value(), 60000u);
    // A volume one voxel larger than a brick along x: two levels of cubes (root side 16),
    // the voxels outside are "don't care", so a constant volume stays one node.
    Volume wide = Volume::create({{9, 8, 8}, AttrType::kU8, std::nullopt}).value();
    auto e = makeRepresentation("gigavoxels").value();
    ASSERT_TRUE(e->build(wide.view()));
    EXPECT_EQ(e->memoryBytes(), 32u);
}

}  // namespace
}  // namespace qs::convert
