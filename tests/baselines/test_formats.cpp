// The baseline file formats: the common header's checks and the payload validators of
// sbr / octree / block444 on hand-damaged files (the block codec itself: tests/codec).
#include <gtest/gtest.h>

#include <array>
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

// A volume of `dims` and `type` that holds `fill` but at the voxels of `set` ({x, y, z, value}).
Volume filledVolume(Dims dims, AttrType type, uint32_t fill, std::initializer_list<std::array<uint32_t, 4>> set = {}) {
    Volume v = Volume::create({dims, type, std::nullopt}).value();
    if (fill)
        for (uint32_t z = 0; z < dims.d; ++z)
            for (uint32_t y = 0; y < dims.h; ++y)
                for (uint32_t x = 0; x < dims.w; ++x) v.set(x, y, z, fill);
    for (const auto& [x, y, z, value] : set) v.set(x, y, z, value);
    return v;
}

// Representation `name` built from v (the build must succeed).
std::unique_ptr<Representation> builtFrom(const std::string& name, const Volume& v) {
    auto r = makeRepresentation(name).value();
    const Status s = r->build(v.view());
    EXPECT_TRUE(s) << name << ": " << s.toString();
    return r;
}

TEST(Octree, BricksOnlyWhereSmaller) {
    // One odd voxel in a constant 16³ volume: two child blocks of 32 bytes down to a 4³
    // brick of 1-bit elements beat one 8³ brick; 200-value noise is stored as bricks (one
    // byte per voxel plus the 8 words of the root block).
    auto a = builtFrom("octree", filledVolume({16, 16, 16}, AttrType::kU8, 0, {{5, 6, 7, 200}}));
    EXPECT_LE(a->memoryBytes(), 32u + 8u + 4u * 32u);
    auto b = builtFrom("octree", test::makeNoise({16, 16, 16}, AttrType::kU8, 200, 3));
    EXPECT_LE(b->memoryBytes(), 32u + 4u * 200u + 32u + 16u * 16u * 16u);
}

TEST(GigaVoxels, NodeTilesAndBrickPool) {
    // A constant volume is the root alone: no tile, no brick (32 bytes of header).
    auto a = builtFrom("gigavoxels", filledVolume({40, 20, 9}, AttrType::kU8, 3));
    EXPECT_EQ(a->memoryBytes(), 32u);
    EXPECT_EQ(a->sample(39, 19, 8).value(), 3u);
    // One odd voxel in 16³: the root's tile (64 bytes) and one 8³ brick of u8 (512 bytes),
    // whatever the voxel's position in the brick; u16 doubles the brick.
    auto b = builtFrom("gigavoxels", filledVolume({16, 16, 16}, AttrType::kU8, 0, {{13, 2, 9, 200}}));
    EXPECT_EQ(b->memoryBytes(), 32u + 64u + 512u);
    EXPECT_EQ(b->sample(13, 2, 9).value(), 200u);
    EXPECT_EQ(b->sample(12, 2, 9).value(), 0u);
    auto d = builtFrom("gigavoxels", filledVolume({16, 16, 16}, AttrType::kU16, 0, {{0, 15, 15, 60000}}));
    EXPECT_EQ(d->memoryBytes(), 32u + 64u + 1024u);
    EXPECT_EQ(d->sample(0, 15, 15).value(), 60000u);
    // A volume one voxel larger than a brick along x: two levels of cubes (root side 16),
    // the voxels outside are "don't care", so a constant volume stays one node; building
    // again replaces the first build.
    const Volume wide = filledVolume({9, 8, 8}, AttrType::kU8, 0);
    auto e = builtFrom("gigavoxels", wide);
    ASSERT_TRUE(e->build(wide.view()));
    EXPECT_EQ(e->memoryBytes(), 32u);
}

// NetCDF-4 (where the build has netcdf-c): the chunking and the chunk cache change the file
// or the queries' cost, never the values; bad options are refused before anything is built.
TEST(Netcdf4, ChunkingAndCacheKeepTheValues) {
    RepresentationOptions columns, cubes, nocache, bad;
    cubes.netcdf.chunkZ = 16;
    cubes.netcdf.chunkXY = 16;
    nocache.netcdf.chunkCacheBytes = 0;
    bad.netcdf.deflateLevel = 10;
    auto probe = makeRepresentation("netcdf4", columns);
    if (!probe) GTEST_SKIP() << "built without QS_WITH_NETCDF";
    test::LayeredParams p;
    p.dims = {37, 29, 45};
    p.type = AttrType::kU16;
    const Volume v = test::makeLayered(p);
    std::vector<std::vector<uint8_t>> files;
    for (const RepresentationOptions& o : {columns, cubes, nocache}) {
        auto r = makeRepresentation("netcdf4", o).value();
        ASSERT_TRUE(r->build(v.view()));
        EXPECT_FALSE(firstDifference(v.view(), r->decode().value().view()));
        std::mt19937 rng(7);
        for (int i = 0; i < 200; ++i) {
            const uint32_t x = rng() % 37, y = rng() % 29, z = rng() % 45;
            ASSERT_EQ(r->sampleUnchecked(x, y, z), v.at(x, y, z));
        }
        files.push_back(r->serialize().value());
    }
    EXPECT_NE(files[0], files[1]);  // other chunks, other file
    EXPECT_EQ(files[0].size(), files[2].size());  // the cache is not in the file
    auto r = makeRepresentation("netcdf4", bad).value();
    const Status s = r->build(v.view());
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("deflate level"), std::string::npos) << s.toString();
    // A payload with a valid checksum that is not a NetCDF file: corrupt, named.
    const std::vector<uint8_t> junk(4096, 0x5A);
    const auto file = detail::makeBaselineFile(sectionId("NC4_"), v.desc(), junk);
    const Status l = makeRepresentation("netcdf4").value()->load(file);
    EXPECT_EQ(l.code(), ErrorCode::kCorrupt);
    EXPECT_NE(l.message().find("NC4_ payload"), std::string::npos) << l.toString();
}

}  // namespace
}  // namespace qs::convert
