// Compact storage (format-spec §15.4 codec 6, §15.5 compressed sections): every compact
// file decodes voxel for voxel to its volume, loads into the same in-memory arrays as the
// mapped file (heightfields re-encoded as the builder encodes them), is deterministic, and
// is rejected with the spec's code when one of its new fields is damaged.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "file_model.h"
#include "qs/detail/brick_codec.h"
#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

using vectors::Bytes;

WriteOptions compact(unsigned threads = 1) {
    WriteOptions wo;
    wo.storage = WriteOptions::Storage::kCompact;
    wo.threads = threads;
    return wo;
}

// The codec ids of a file's HDIR as stored (a reader transcodes codec 6 at load).
std::vector<uint8_t> storedCodecs(const Bytes& file) {
    const vectors::FileModel m = vectors::parseModel(file);
    std::vector<uint8_t> ids;
    for (const auto& s : m.sections)
        if (s.id == kSectionHfDirectory && !(s.flags & 2u))
            for (size_t r = 0; r + 16 < s.bytes.size(); r += 16) ids.push_back(s.bytes[r]);
    return ids;
}

void expectSameVolume(const QuadStack& a, const Volume& v) {
    auto back = a.decode();
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_FALSE(firstDifference(v.view(), back->view()).has_value());
}

// Noise in 2 × 2 × 2 cells of one value: not layered, yet with repeats a compressor finds
// (so that bricks stay in their storage form in a compact file).
Volume cellNoise(Dims cells, AttrType type, uint32_t values, uint64_t seed) {
    const Volume c = test::makeNoise(cells, type, values, seed);
    Volume v = Volume::create({{2 * cells.w, 2 * cells.h, 2 * cells.d}, type, std::nullopt}).value();
    for (uint32_t z = 0; z < 2 * cells.d; ++z)
        for (uint32_t y = 0; y < 2 * cells.h; ++y)
            for (uint32_t x = 0; x < 2 * cells.w; ++x) v.set(x, y, z, c.view().at(x / 2, y / 2, z / 2));
    return v;
}

struct Case {
    const char* name;
    Volume volume;
    BuildOptions options;
};

std::vector<Case> cases() {
    std::vector<Case> out;
    test::LayeredParams p;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        p.seed = seed;
        out.push_back({"layered", test::makeLayered(p), {}});
    }
    p = {};
    p.dims = {40, 23, 31};
    p.type = AttrType::kU16;
    out.push_back({"layered_u16", test::makeLayered(p), {}});
    p.type = AttrType::kU32;
    p.dims = {9, 7, 300};
    out.push_back({"layered_u32_tall", test::makeLayered(p), {}});
    out.push_back({"noise_bricks", test::makeNoise({23, 19, 17}, AttrType::kU8, 9, 3), {}});
    out.push_back({"many_runs", test::makeManyRuns({16, 12, 64}, AttrType::kU16, 5), {}});
    // Palette indices 200 to 203 in the bricks (a slab below holds values 0 to 199): their
    // storage form has the 8 bits a packed brick of them has, and is still re-encoded (it
    // is in a compressed BDAT).
    {
        Volume v = cellNoise({20, 17, 14}, AttrType::kU8, 4, 11);
        for (uint32_t z = 0; z < v.dims().d; ++z)
            for (uint32_t y = 0; y < v.dims().h; ++y)
                for (uint32_t x = 0; x < v.dims().w; ++x)
                    v.set(x, y, z, z < 2 ? (x * 34 + y) % 200 : 200 + v.view().at(x, y, z));
        out.push_back({"cells_u8_high_indices", std::move(v), {}});
    }
    BuildOptions rice;
    rice.heightfields.codec = CodecChoice::kRice;
    p = {};
    out.push_back({"layered_rice", test::makeLayered(p), rice});
    BuildOptions raw;
    raw.heightfields.codec = CodecChoice::kRaw;
    out.push_back({"layered_raw", test::makeLayered(p), raw});
    return out;
}

TEST(Compact, RoundTripIsBitExactDeterministicAndSmaller) {
    const std::string path = ::testing::TempDir() + "/compact.qs";
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        BuildOptions o = c.options;
        o.threads = 1;
        QuadStack q = buildQuadStack(c.volume.view(), o).value();
        q.setMipmaps(buildMipmaps(q, {}).value());
        const Bytes mapped = serialize(q).value();
        const Bytes small = serialize(q, compact()).value();
        EXPECT_EQ(serialize(q, compact(2)).value(), small) << "thread count changed the bytes";
        EXPECT_LE(small.size(), mapped.size());
        ASSERT_TRUE(writeFile(q, path, compact()));
        ReadOptions full;
        full.checkInvariant = true;
        FileInfo fi;
        auto back = readFile(path, full, &fi);
        ASSERT_TRUE(back) << back.status().toString();
        expectSameVolume(*back, c.volume);
        EXPECT_EQ(fi.minor, 1);
        EXPECT_TRUE(fi.features & kFeatureCompressed);
        bool anyCompressed = false;
        for (const SectionInfo& s : fi.sections) {
            anyCompressed |= s.uncompressedSize != 0;
            if (s.uncompressedSize) EXPECT_GT(s.uncompressedSize, s.size);
        }
        EXPECT_TRUE(anyCompressed);
        // The same in-memory layout as the mapped file's, but for the heightfields, which
        // hold the same heights (re-encoded under auto).
        const QuadStackSections& a = q.sections();
        const QuadStackSections& b = back->sections();
        ASSERT_EQ(a.nodes.size(), b.nodes.size());
        EXPECT_EQ(0, std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size_bytes()));
        ASSERT_EQ(a.intervals.size(), b.intervals.size());
        EXPECT_EQ(0, std::memcmp(a.intervals.data(), b.intervals.data(), a.intervals.size_bytes()));
        ASSERT_EQ(a.mipmaps.size(), b.mipmaps.size());
        EXPECT_EQ(0, std::memcmp(a.mipmaps.data(), b.mipmaps.data(), a.mipmaps.size()));
        // Bricks stored in their storage form load as the builder's codes, byte for byte.
        ASSERT_EQ(a.bricks.size(), b.bricks.size());
        EXPECT_EQ(0, std::memcmp(a.bricks.data(), b.bricks.data(), a.bricks.size_bytes()));
        ASSERT_EQ(a.brickData.size(), b.brickData.size());
        EXPECT_EQ(0, std::memcmp(a.brickData.data(), b.brickData.data(), a.brickData.size()));
        ASSERT_EQ(a.heightfields.size(), b.heightfields.size());
        const std::vector<layout::Rect> domains = heightfieldDomains(q);
        for (size_t i = 0; i + 1 < a.heightfields.size(); ++i) {
            if (!domains[i].w) continue;
            std::vector<uint32_t> ha(domains[i].area()), hb(domains[i].area());
            ASSERT_TRUE(decodeHeightfield(a.heightfields[i], a.heightfieldData.data() + a.heightfields[i].offset,
                                          a.heightfields[i + 1].offset - a.heightfields[i].offset, domains[i].w,
                                          domains[i].h, ha));
            ASSERT_TRUE(decodeHeightfield(b.heightfields[i], b.heightfieldData.data() + b.heightfields[i].offset,
                                          b.heightfields[i + 1].offset - b.heightfields[i].offset, domains[i].w,
                                          domains[i].h, hb));
            EXPECT_EQ(ha, hb) << "heightfield " << i;
            EXPECT_EQ(a.heightfields[i].depth, b.heightfields[i].depth);
        }
        // Written again from what was read: the same bytes.
        EXPECT_EQ(serialize(*back, compact()).value(), small);
        // And the mapped file of what was read is a file of the same volume.
        expectSameVolume(readMemory(serialize(*back).value()).value(), c.volume);
    }
    std::remove(path.c_str());
}

// The extent of each brick of q: its naming node's rectangle × its depth.
std::vector<detail::brick::BrickDims> brickExtents(const QuadStack& q) {
    const QuadStackSections& s = q.sections();
    std::vector<detail::brick::BrickDims> dims(size_t(q.brickCount()));
    const std::vector<layout::Rect> rects = q.nodeRects();
    for (uint64_t n = 0; n < q.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i)
            if (layout::isBrickAttr(s.intervals[i].attr)) {
                const uint32_t b = s.intervals[i].attr - layout::kBrickAttr;
                dims[b] = {rects[n].w, rects[n].h, s.bricks[b].depth};
            }
    return dims;
}

// Bricks in their storage form (layout 1 at whole bytes): written by the compact writer
// (BDAT then decompresses to more bytes than the block codes), valid in any file, and
// re-encoded by the reader into the builder's codes, for u8 and for palette indices that
// need two bytes.
TEST(Compact, BricksInTheirStorageForm) {
    namespace bk = detail::brick;
    std::vector<Case> vols;
    vols.push_back({"noise_u8", test::makeNoise({40, 36, 30}, AttrType::kU8, 12, 7), {}});
    // 300 values (two bytes a voxel in the storage form) in 2 × 2 × 2 cells.
    vols.push_back({"cells_u16_300", cellNoise({17, 15, 12}, AttrType::kU16, 300, 8), {}});
    for (const Case& c : vols) {
        SCOPED_TRACE(c.name);
        const QuadStack q = buildQuadStack(c.volume.view()).value();
        ASSERT_GT(q.brickCount(), 0u);
        FileInfo fi;
        const Bytes small = serialize(q, compact()).value();
        const QuadStack back = readMemory(small, {}, &fi).value();
        expectSameVolume(back, c.volume);
        for (const SectionInfo& s : fi.sections)
            if (s.id == kSectionBrickData) {
                EXPECT_GT(s.uncompressedSize, q.sections().brickData.size()) << "BDAT not in the storage form";
                EXPECT_LT(s.size, q.sections().brickData.size());
            }
        // A mapped file whose bricks are in their storage form.
        const QuadStackSections& s = q.sections();
        const std::vector<bk::BrickDims> dims = brickExtents(q);
        std::vector<layout::BrickRecord> recs(s.bricks.begin(), s.bricks.end());
        std::vector<uint8_t> data;
        uint32_t widest = 0;
        for (size_t i = 0; i < dims.size(); ++i) {
            std::vector<uint8_t> stored;
            ASSERT_TRUE(bk::encodeStoredBrick(bk::BrickView(s.brickData.data() + s.bricks[i].offset, dims[i], q.type()), stored));
            ASSERT_TRUE(bk::isStoredForm(stored.data()));
            ASSERT_TRUE(bk::checkBrick(stored, dims[i], q.type(), "stored"));
            widest = std::max<uint32_t>(widest, stored[10]);
            recs[i].offset = data.size();
            data.insert(data.end(), stored.begin(), stored.end());
        }
        recs.back().offset = data.size();
        EXPECT_EQ(widest, c.volume.type() == AttrType::kU8 ? 8u : 16u);
        QuadStack withStored = q;
        withStored.setBricks(recs, data);
        expectSameVolume(withStored, c.volume);  // random access as it is
        ReadOptions full;
        full.checkInvariant = true;
        const QuadStack loaded = readMemory(serialize(withStored).value(), full).value();
        ASSERT_EQ(loaded.sections().brickData.size(), s.brickData.size());
        EXPECT_EQ(0, std::memcmp(loaded.sections().brickData.data(), s.brickData.data(), s.brickData.size()));
        EXPECT_EQ(0, std::memcmp(loaded.sections().bricks.data(), s.bricks.data(), s.bricks.size_bytes()));
        expectSameVolume(loaded, c.volume);
    }
}

TEST(Compact, Codec6AloneAndCompressionAlone) {
    test::LayeredParams p;
    const Volume v = test::makeLayered(p);
    const QuadStack q = buildQuadStack(v.view()).value();
    const uint8_t kCodec6 = 6;
    {
        // Codec 6 without compression: smaller than raw16 already.
        BuildOptions raw;
        raw.heightfields.codec = CodecChoice::kRaw;
        raw.brickLeaves = false;  // raw16 stacks would all become bricks
        const QuadStack r = buildQuadStack(v.view(), raw).value();
        WriteOptions wo = compact();
        wo.compressSections = false;
        const Bytes file = serialize(r, wo).value();
        ASSERT_GT(r.heightfieldCount(), 0u);
        const std::vector<uint8_t> codecs = storedCodecs(file);
        EXPECT_NE(std::find(codecs.begin(), codecs.end(), kCodec6), codecs.end());
        FileInfo fi;
        expectSameVolume(readMemory(file, {}, &fi).value(), v);
        EXPECT_EQ(fi.features & (kFeatureCodec6 | kFeatureCompressed), kFeatureCodec6);
        EXPECT_LT(file.size(), serialize(r).value().size());
    }
    {
        WriteOptions wo = compact();
        wo.residualHeightfields = false;
        const Bytes file = serialize(q, wo).value();
        const std::vector<uint8_t> codecs = storedCodecs(file);
        EXPECT_EQ(std::find(codecs.begin(), codecs.end(), kCodec6), codecs.end());
        FileInfo fi;
        const QuadStack back = readMemory(file, {}, &fi).value();
        expectSameVolume(back, v);
        EXPECT_EQ(fi.features & (kFeatureCodec6 | kFeatureCompressed), kFeatureCompressed);
        // Without codec 6 the heightfields load as they were written, byte for byte.
        ASSERT_EQ(back.sections().heightfieldData.size(), q.sections().heightfieldData.size());
        EXPECT_EQ(0, std::memcmp(back.sections().heightfieldData.data(), q.sections().heightfieldData.data(),
                                 q.sections().heightfieldData.size()));
    }
    {
        // Mapped storage is the 1.0 file of before, byte for byte.
        WriteOptions wo;
        EXPECT_EQ(serialize(q, wo).value(), serialize(q).value());
        FileInfo fi;
        ASSERT_TRUE(readMemory(serialize(q).value(), {}, &fi));
        EXPECT_EQ(fi.minor, 0);
    }
}

// A lossy build's heights lie on the quantiser's grid: loaded back from a compact file they
// are coded on it again (not larger in memory than built), and decode to the same voxels.
TEST(Compact, LossyHeightsKeepTheirGridInMemory) {
    test::LayeredParams p;
    p.dims = {48, 40, 40};
    const Volume v = test::makeLayered(p);
    for (const uint32_t e : {1u, 2u}) {
        BuildOptions o;
        o.lossy.maxError = e;
        const QuadStack q = buildQuadStack(v.view(), o).value();
        const QuadStack back = readMemory(serialize(q, compact()).value()).value();
        EXPECT_LE(back.coreBytes(), q.coreBytes()) << "max error " << e;
        const Volume a = q.decode().value(), b = back.decode().value();
        EXPECT_FALSE(firstDifference(a.view(), b.view()).has_value());
    }
}

TEST(Compact, SeveralVariables) {
    test::LayeredParams p;
    p.dims = {30, 20, 16};
    const Volume a = test::makeLayered(p);
    p.seed = 7;
    const Volume b = test::makeLayered(p);
    Dataset ds;
    ds.variables.push_back({"units", "", 1.0, 0.0, buildQuadStack(a.view()).value()});
    ds.variables.push_back({"litho", "", 1.0, 0.0, buildQuadStack(b.view()).value()});
    const Bytes file = serialize(ds, compact()).value();
    EXPECT_LT(file.size(), serialize(ds).value().size());
    FileInfo fi;
    const Dataset back = readDatasetMemory(file, {}, &fi).value();
    EXPECT_TRUE(fi.features & kFeatureVariables);
    EXPECT_TRUE(fi.features & kFeatureCompressed);
    ASSERT_EQ(back.variables.size(), 2u);
    expectSameVolume(back.variables[0].data, a);
    expectSameVolume(back.variables[1].data, b);
}

// Damage to the new fields: every flipped byte of a compressed section's header, and
// every prefix of a compact file, is rejected or decodes to the volume; never a crash.
TEST(Compact, DamagedCompactFilesAreRejectedOrExact) {
    test::LayeredParams p;
    p.dims = {21, 17, 20};
    const Volume v = test::makeLayered(p);
    const Bytes file = serialize(buildQuadStack(v.view()).value(), compact()).value();
    for (size_t cut = 0; cut < file.size(); cut += 7) {
        auto r = readMemory(std::span<const uint8_t>(file.data(), cut));
        EXPECT_FALSE(r) << "prefix of " << cut << " bytes loaded";
    }
    const vectors::FileModel m = vectors::parseModel(file);
    for (size_t k = 0; k < m.sections.size(); ++k) {
        if (!(m.sections[k].flags & 2u)) continue;
        for (size_t byte = 0; byte < std::min<size_t>(m.sections[k].bytes.size(), 40); ++byte)
            for (const uint8_t flip : {uint8_t(1), uint8_t(0x80)}) {
                vectors::FileModel d = m;
                d.sections[k].bytes[byte] ^= flip;
                const Bytes bad = vectors::emit(d);
                ReadOptions full;
                full.checkInvariant = true;
                auto r = readMemory(bad, full);
                if (r) {
                    expectSameVolume(*r, v);  // a flip LZMA2 does not see (or that decodes the same)
                } else {
                    const ErrorCode c = r.status().code();
                    EXPECT_TRUE(c == ErrorCode::kCorrupt || c == ErrorCode::kLimitExceeded ||
                                c == ErrorCode::kInvariantViolation || c == ErrorCode::kUnknownCodec)
                        << r.status().toString();
                }
            }
    }
}

// A section larger than twice compressionPartBytes is compressed in parts (each starting
// with a dictionary reset) and decoded in parallel: the same volume, the same bytes with
// one worker or two, and every damaged byte of a part's chunks rejected or exact.
TEST(Compact, SectionsCompressedInParts) {
    test::LayeredParams p;
    p.dims = {96, 80, 40};
    const Volume v = test::makeLayered(p);
    const QuadStack q = buildQuadStack(v.view()).value();
    WriteOptions parts = compact();
    parts.compressionPartBytes = 4096;
    const Bytes file = serialize(q, parts).value();
    WriteOptions two = parts;
    two.threads = 2;
    EXPECT_EQ(serialize(q, two).value(), file) << "thread count changed the bytes";
    FileInfo fi;
    ReadOptions full;
    full.checkInvariant = true;
    const QuadStack back = readMemory(file, full, &fi).value();
    expectSameVolume(back, v);
    bool parted = false;
    for (const SectionInfo& s : fi.sections) parted |= s.uncompressedSize > 2 * parts.compressionPartBytes;
    ASSERT_TRUE(parted) << "no section large enough to be compressed in parts";
    // The same arrays as the file written in one part.
    const QuadStack one = readMemory(serialize(q, compact()).value()).value();
    ASSERT_EQ(one.sections().heightfieldData.size(), back.sections().heightfieldData.size());
    EXPECT_EQ(0, std::memcmp(one.sections().heightfieldData.data(), back.sections().heightfieldData.data(),
                             back.sections().heightfieldData.size()));
    const vectors::FileModel m = vectors::parseModel(file);
    for (size_t k = 0; k < m.sections.size(); ++k) {
        if (!(m.sections[k].flags & 2u) || m.sections[k].bytes.size() < 4096) continue;
        for (size_t byte = 16; byte < m.sections[k].bytes.size(); byte += 97) {
            vectors::FileModel d = m;
            d.sections[k].bytes[byte] ^= 0x21;
            auto r = readMemory(vectors::emit(d), full);
            if (r) {
                expectSameVolume(*r, v);
            } else {
                const ErrorCode c = r.status().code();
                EXPECT_TRUE(c == ErrorCode::kCorrupt || c == ErrorCode::kLimitExceeded ||
                            c == ErrorCode::kInvariantViolation || c == ErrorCode::kUnknownCodec)
                    << r.status().toString();
            }
        }
    }
}

}  // namespace
}  // namespace qs
