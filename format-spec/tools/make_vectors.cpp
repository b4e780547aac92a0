// qs_make_vectors: regenerates the test vectors of format-spec/vectors (the valid files
// with the SHA-256 of their decoded volume, the invalid files with the error code a
// reader must report) and prints the annotated hex dump that closes the specification.
//
//   qs_make_vectors OUT_DIR          writes OUT_DIR/*.qs, OUT_DIR/MANIFEST,
//                                    OUT_DIR/invalid/*.qs, OUT_DIR/invalid/MANIFEST
//   qs_make_vectors --hexdump FILE   prints the annotated hex dump of FILE
//
// The vectors are kept forever: run this only to add vectors on purpose (see
// format-spec/vectors/README.md). Valid files come from the builder with the raw codecs
// (codecs 1-3 of the spec). Invalid files are valid ones with exactly one defect: parts
// are edited (file_model.h) and emitted with the canonical layout and fresh checksums,
// unless the defect is about the layout or a checksum. Before writing, every file is
// checked against libqs: valid ones load with full validation and decode to the source
// volume, invalid ones fail with the stated code.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>

#include "file_model.h"
#include "hexdump.h"
#include "qs/qs.h"
#include "sha256.h"
#include "volumes.h"

namespace qs::vectors {

namespace {

namespace fs = std::filesystem;

void writeBytes(const fs::path& path, const Bytes& bytes) {
    Status s = writeFileAtomic(path.string(), bytes);
    if (!s) throw std::runtime_error(s.toString());
}

Bytes readBytes(const fs::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot open " + path.string());
    return Bytes(std::istreambuf_iterator<char>(f), {});
}

template <typename T>
T orThrow(Expected<T> e, const std::string& what) {
    if (!e) throw std::runtime_error(what + ": " + e.status().toString());
    return std::move(e).value();
}

// --- valid vectors --------------------------------------------------------------------

struct Valid {
    std::string name, description;
    Volume volume;
    Bytes bytes;
};

BuildOptions rawCodecs() {
    BuildOptions o;
    o.threads = 1;
    o.heightfields.codec = CodecChoice::kRaw;
    return o;
}

QuadStack build(const Volume& v) { return orThrow(buildQuadStack(v.view(), rawCodecs()), "build"); }

Bytes bytesOf(const QuadStack& q, const WriteOptions& wo = {}) { return orThrow(serialize(q, wo), "serialize"); }

// 3 x 2 x 4 u8: a root gstack 1 / * / 2 over two children that resolve the wildcard with
// different units, i.e. a tree, two raw16 heightfields and an inline top, in 528 bytes.
Volume tinyVolume() {
    Volume v = Volume::create({{3, 2, 4}, AttrType::kU8, std::nullopt}).value();
    const uint32_t cols[6][4] = {{1, 1, 2, 2}, {1, 2, 2, 2}, {1, 1, 2, 2}, {1, 1, 3, 2}, {1, 3, 3, 2}, {1, 1, 4, 2}};
    for (uint32_t c = 0; c < 6; ++c)
        for (uint32_t z = 0; z < 4; ++z) v.set(c % 3, c / 3, z, cols[c][z]);
    return v;
}

// A tall volume whose unit boundary spans more than 65535 voxels: a raw32 heightfield.
Volume tallVolume() {
    Volume v = Volume::create({{3, 2, 70000}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 3; ++x) {
            const uint32_t boundary = 10 + (x + 3 * y) * 13500;
            for (uint32_t z = 0; z < 70000; ++z) v.set(x, y, z, z < boundary ? 1 : 2);
        }
    return v;
}

AttributeTable sampleAttributes(AttrType t) {
    AttributeTable a;
    a.set({materialValue(1, t), "unit one", {200, 100, 50, 255}, {{"lithology", "sand"}, {"age_ma", "2.6"}}});
    a.set({materialValue(2, t), "unit two", {90, 140, 200, 255}, {}});
    a.set({0, "air", {0, 0, 0, 0}, {{"transparent", "yes"}}});
    return a;
}

Georeference sampleGeoref() {
    Georeference g = Georeference::fromOriginSpacing({155000.0, 463000.0, -60.0}, {25.0, 25.0, 0.5}, 0.0);
    g.epsg = 28992;
    g.wkt = "PROJCRS[\"Amersfoort / RD New\",BASEGEOGCRS[\"Amersfoort\"],ID[\"EPSG\",28992]]";
    g.verticalDatum = "NAP";
    g.linearUnit = "metre";
    return g;
}

const char* kMetadata =
    "{\"creator\":\"qs_make_vectors\",\"build\":{\"codec\":\"raw\",\"merge\":true},"
    "\"source\":{\"family\":\"layered\",\"seed\":11},\"created\":\"2024-01-01T00:00:00Z\"}";

std::vector<Valid> validVectors() {
    std::vector<Valid> out;
    auto add = [&](std::string name, std::string description, Volume v, Bytes bytes) {
        out.push_back({std::move(name), std::move(description), std::move(v), std::move(bytes)});
    };
    {
        Volume v = tinyVolume();
        add("tiny_3x2x4_u8.qs", "the annotated example of the specification (section 17)", v, bytesOf(build(v)));
    }
    {
        // libqs writes constant tops below 2^31 inline; codec 1 (constant) is still valid
        // for them: the tiny file with its inline top 4 moved into a constant record.
        Volume v = tinyVolume();
        FileModel m = parseModel(out.front().bytes);
        Bytes& hdir = m.get(kSectionHfDirectory).bytes;
        Bytes rec(16, 0);
        rec[0] = uint8_t(layout::HfCodec::kConstant);
        wr32(rec, 4, 4);                              // Base: the height
        wr64(rec, 8, rd64(hdir, hdir.size() - 8));    // Offset: the end of the data (no payload)
        const uint32_t index = uint32_t(hdir.size() / 16 - 1);
        hdir.insert(hdir.end() - 16, rec.begin(), rec.end());
        wr32(m.get(kSectionGstacks).bytes, 2 * 8 + 4, index);  // interval 2 (value 2, top 4)
        add("constant_codec_3x2x4_u8.qs", "the example with a top stored as codec 1 (constant) instead of inline", v,
            emit(m));
    }
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        QuadStack q = build(v);
        q.setAttributes(sampleAttributes(AttrType::kU8));
        q.setGeoref(sampleGeoref());
        q.setMetadata(kMetadata);
        add("layered_37x29x24_u8_optional.qs", "non-power-of-two plane, every optional section but MIPS", v,
            bytesOf(q));
    }
    {
        Volume v = layered({{64, 64, 32}, AttrType::kU16, 8, 3, false, true});
        add("layered_64x64x32_u16.qs", "power-of-two plane, u16, required sections only", v, bytesOf(build(v)));
    }
    {
        Volume v = layered({{1, 61, 18}, AttrType::kU8, 5, 7, true, false});
        add("strip_1x61x18_u8.qs", "1 x N plane: nodes split only along y (2 children)", v, bytesOf(build(v)));
    }
    {
        Volume v = layered({{45, 1, 13}, AttrType::kU16, 4, 6, false, true});
        add("strip_45x1x13_u16.qs", "N x 1 plane: nodes split only along x (2 children)", v, bytesOf(build(v)));
    }
    {
        Volume v = layered({{23, 17, 40}, AttrType::kU32, 7, 7, true, true});
        v.setNodata(0);
        QuadStack q = build(v);
        q.setAttributes(sampleAttributes(AttrType::kU32));
        add("layered_23x17x40_u32_nodata.qs", "u32 with a nodata value and an attribute table", v, bytesOf(q));
    }
    {
        Volume v = Volume::create({{1, 1, 1}, AttrType::kU8, std::nullopt}).value();
        v.set(0, 0, 0, 42);
        add("single_voxel_1x1x1_u8.qs", "the smallest volume: one node, one interval", v, bytesOf(build(v)));
    }
    {
        Volume v = Volume::create({{5, 3, 7}, AttrType::kU16, std::nullopt}).value();
        for (uint64_t i = 0; i < v.dims().voxels(); ++i) v.set(i, 777);
        add("uniform_5x3x7_u16.qs", "one value everywhere: a single inline top, no heightfield record", v,
            bytesOf(build(v)));
    }
    {
        Volume v = noise({9, 7, 5}, AttrType::kU8, 3, 9);
        add("noise_9x7x5_u8.qs", "independent random voxels: a deep tree with 1 x 1 leaves", v, bytesOf(build(v)));
    }
    {
        Volume v = tallVolume();
        add("tall_3x2x70000_u8_raw32.qs", "a boundary spanning more than 65535 voxels: codec 3 (raw32)", v,
            bytesOf(build(v)));
    }
    {
        Volume v = layered({{16, 16, 16}, AttrType::kU8, 4, 7, true, true});
        WriteOptions wo;
        const std::string text = "an optional section this reader does not know";
        wo.extraSections.push_back({sectionId("XTRA"), 0, Bytes(text.begin(), text.end())});
        add("unknown_optional_section_16x16x16_u8.qs", "an unknown optional section 'XTRA' that readers skip", v,
            bytesOf(build(v), wo));
    }
    {
        // What a later 1.x writer may produce: a newer minor version, unused flag bits set,
        // fields appended to GEOR and ATTR, and a new optional section. A 1.0 reader reads it.
        Volume v = layered({{20, 12, 10}, AttrType::kU8, 3, 3, true, false});
        QuadStack q = build(v);
        q.setAttributes(sampleAttributes(AttrType::kU8));
        q.setGeoref(sampleGeoref());
        FileModel m = parseModel(bytesOf(q));
        wr16(m.header, kOffVersionMinor, 1);
        wr32(m.header, kOffHeaderFlags, 1u << 1);
        append32(m.get(kSectionGeoref).bytes, 0x12345678);
        append32(m.get(kSectionAttributes).bytes, 0);
        m.get(kSectionAttributes).flags |= 1u << 3;
        const std::string text = "a section added by version 1.1";
        m.sections.push_back({sectionId("NEW1"), 1u << 1, Bytes(text.begin(), text.end())});
        add("minor_1_1_extensions_20x12x10_u8.qs",
            "version 1.1: unused flag bits, appended GEOR/ATTR fields, a new optional section", v, emit(m));
    }
    return out;
}

// --- invalid vectors ------------------------------------------------------------------

struct Invalid {
    std::string name;
    ErrorCode code;
    std::string description;
    Bytes bytes;
};

// The arrays of a valid file, for choosing what to break.
struct Parts {
    QuadStack q;
    std::vector<layout::Rect> rects;
    std::vector<uint32_t> depths, parent;
    uint32_t numNodes = 0, numHf = 0;

    explicit Parts(const Bytes& file) : q(orThrow(readMemory(file), "analyse")) {
        rects = q.nodeRects();
        depths = q.nodeDepths();
        numNodes = uint32_t(q.nodeCount());
        numHf = uint32_t(q.heightfieldCount());
        parent.assign(numNodes, 0);
        for (uint32_t n = 0; n < numNodes; ++n)
            if (node(n).firstChild)
                for (uint32_t k = 0; k < layout::childCount(rects[n]); ++k) parent[node(n).firstChild + k] = n;
    }
    const layout::Node& node(uint32_t n) const { return q.sections().nodes[n]; }
    const layout::Interval& interval(uint32_t i) const { return q.sections().intervals[i]; }
    const layout::HeightfieldRecord& hf(uint32_t i) const { return q.sections().heightfields[i]; }
    uint32_t ancestorAt(uint32_t n, uint32_t depth) const {
        while (depths[n] > depth) n = parent[n];
        return n;
    }
    // First node (after `from`) that satisfies pred.
    uint32_t findNode(const std::function<bool(uint32_t)>& pred, const char* what, uint32_t from = 0) const {
        for (uint32_t n = from; n < numNodes; ++n)
            if (pred(n)) return n;
        throw std::runtime_error(std::string("no node that is ") + what);
    }
    uint32_t findHf(const std::function<bool(uint32_t)>& pred, const char* what) const {
        for (uint32_t i = 0; i < numHf; ++i)
            if (pred(i)) return i;
        throw std::runtime_error(std::string("no heightfield that is ") + what);
    }
    uint32_t area(uint32_t hf) const {
        for (uint32_t n = 0; n < numNodes; ++n)
            for (uint32_t i = node(n).firstInterval; i < node(n + 1).firstInterval; ++i)
                if (interval(i).top == hf) return uint32_t(rects[ancestorAt(n, this->hf(hf).depth)].area());
        throw std::runtime_error("unreferenced heightfield");
    }
};

void setNode(FileModel& m, uint32_t n, uint32_t firstChild, uint32_t firstInterval) {
    Bytes& b = m.get(kSectionTree).bytes;
    wr32(b, 8 * size_t(n), firstChild);
    wr32(b, 8 * size_t(n) + 4, firstInterval);
}
void setInterval(FileModel& m, uint32_t i, uint32_t attr, uint32_t top) {
    Bytes& b = m.get(kSectionGstacks).bytes;
    wr32(b, 8 * size_t(i), attr);
    wr32(b, 8 * size_t(i) + 4, top);
}
Bytes& hdir(FileModel& m) { return m.get(kSectionHfDirectory).bytes; }
size_t hfAt(uint32_t i) { return 16 * size_t(i); }  // record i in HDIR

// The ATTR section written field by field (§6.6), to break one field at a time.
struct AttrWriter {
    Bytes b;
    AttrWriter& u32(uint32_t v) { return append32(b, v), *this; }
    AttrWriter& rgba() { return u32(0xFF336699u); }
    AttrWriter& str(const std::string& s, uint32_t declared = UINT32_MAX) {
        u32(declared == UINT32_MAX ? uint32_t(s.size()) : declared);
        b.insert(b.end(), s.begin(), s.end());
        return *this;
    }
};

std::vector<Invalid> invalidVectors(const std::vector<Valid>& valid) {
    auto find = [&](const std::string& name) -> const Bytes& {
        for (const Valid& v : valid)
            if (v.name == name) return v.bytes;
        throw std::runtime_error("no valid vector " + name);
    };
    const Bytes& base = find("layered_37x29x24_u8_optional.qs");
    const Bytes& tiny = find("tiny_3x2x4_u8.qs");
    const Bytes& tall = find("tall_3x2x70000_u8_raw32.qs");
    const Bytes& deep = find("noise_9x7x5_u8.qs");
    const Parts P(base), D(deep), T(tall);

    std::vector<Invalid> out;
    auto add = [&](std::string name, ErrorCode code, std::string description, Bytes bytes) {
        out.push_back({std::move(name) + ".qs", code, std::move(description), std::move(bytes)});
    };
    // A copy of `file` with the header patched and the header checksum recomputed.
    auto header = [](const Bytes& file, const std::function<void(Bytes&)>& patch, bool rehash = true) {
        Bytes b = file;
        patch(b);
        if (rehash) rehashHeader(b);
        return b;
    };
    // The parts of `file`, patched, emitted with fresh checksums.
    auto parts = [](const Bytes& file, const std::function<void(FileModel&)>& patch) {
        FileModel m = parseModel(file);
        patch(m);
        return emit(m);
    };
    using E = ErrorCode;

    // Container: magic, version, sizes, checksums, directory (§4, §5, §11.1 steps 1-10).
    add("bad_magic", E::kBadMagic, "Magic_Number byte 1 is 'X' instead of 'Q'",
        header(tiny, [](Bytes& b) { b[1] = 'X'; }, false));
    add("version_major_2", E::kUnsupportedVersion, "Version_Major = 2",
        header(tiny, [](Bytes& b) { wr16(b, kOffVersionMajor, 2); }, false));
    add("version_major_0", E::kUnsupportedVersion, "Version_Major = 0",
        header(tiny, [](Bytes& b) { wr16(b, kOffVersionMajor, 0); }, false));
    add("empty", E::kTruncated, "a file of 0 bytes", {});
    add("truncated_magic", E::kTruncated, "the first 5 bytes of a valid file", Bytes(tiny.begin(), tiny.begin() + 5));
    add("truncated_header", E::kTruncated, "the first 40 bytes of a valid file",
        Bytes(tiny.begin(), tiny.begin() + 40));
    add("truncated_directory", E::kTruncated, "cut inside the section directory",
        Bytes(tiny.begin(), tiny.begin() + 100));
    add("truncated_section", E::kTruncated, "cut inside a section (File_Size is larger than the file)",
        Bytes(base.begin(), base.begin() + ptrdiff_t(base.size() / 2)));
    add("trailing_bytes", E::kCorrupt, "16 bytes appended after File_Size", [&] {
        Bytes b = tiny;
        b.resize(b.size() + 16, 0);
        return b;
    }());
    add("too_many_sections", E::kLimitExceeded, "Section_Count = 1025",
        header(tiny, [](Bytes& b) { wr32(b, kOffSectionCount, 1025); }, false));
    add("header_checksum_mismatch", E::kChecksumMismatch, "bit 0 of Width flipped, Header_Checksum not updated",
        header(tiny, [](Bytes& b) { b[kOffWidth] ^= 1; }, false));
    add("directory_checksum_mismatch", E::kChecksumMismatch,
        "a bit of a Section_Checksum flipped, Header_Checksum not updated",
        header(tiny, [](Bytes& b) { b[kHeaderSize + 24] ^= 0x10; }, false));
    add("section_checksum_mismatch", E::kChecksumMismatch, "a bit of the TREE section flipped", [&] {
        Bytes b = base;
        b[size_t(rd64(b, kHeaderSize + 8))] ^= 0x04;
        return b;
    }());
    add("file_size_smaller", E::kCorrupt, "File_Size is 8 less than the file",
        header(tiny, [](Bytes& b) { wr64(b, kOffFileSize, b.size() - 8); }));
    add("directory_offset", E::kCorrupt, "Directory_Offset = 128",
        header(tiny, [](Bytes& b) { wr64(b, kOffDirectoryOffset, 128); }));
    add("reserved_header_flag", E::kCorrupt, "Header_Flags bit 16 (reserved) set",
        header(tiny, [](Bytes& b) { wr32(b, kOffHeaderFlags, 1u << 16); }));
    add("bad_attribute_type", E::kCorrupt, "Attribute_Type = 3",
        header(tiny, [](Bytes& b) { b[kOffAttributeType] = 3; }));
    add("reserved_header_byte", E::kCorrupt, "header byte 29 (reserved) is 1",
        header(tiny, [](Bytes& b) { b[kOffAttributeType + 1] = 1; }));
    add("nodata_without_flag", E::kCorrupt, "Nodata_Value = 5 while Has_Nodata is clear",
        header(tiny, [](Bytes& b) { wr32(b, kOffNodata, 5); }));
    add("nodata_out_of_range", E::kCorrupt, "u8 file with Has_Nodata and Nodata_Value = 300", header(tiny, [](Bytes& b) {
            wr32(b, kOffHeaderFlags, 1);
            wr32(b, kOffNodata, 300);
        }));
    add("zero_width", E::kCorrupt, "Width = 0", header(tiny, [](Bytes& b) { wr32(b, kOffWidth, 0); }));
    add("dims_overflow", E::kDimsOverflow, "Width = Height = Depth = 2^32 - 1: the byte size overflows 63 bits",
        header(tiny, [](Bytes& b) {
            for (size_t off : {kOffWidth, kOffHeight, kOffDepth}) wr32(b, off, 0xFFFFFFFFu);
        }));
    add("reserved_section_flag", E::kCorrupt, "Section_Flags bit 16 (reserved) set on TREE",
        parts(tiny, [](FileModel& m) { m.get(kSectionTree).flags |= 1u << 16; }));
    add("section_offset_not_canonical", E::kCorrupt,
        "a section 64 bytes later than the first 64-aligned offset after the previous one", [&] {
            Bytes b = tiny;
            const size_t e = kHeaderSize + kDirectoryEntrySize;  // entry 1
            const uint64_t off = rd64(b, e + 8);
            b.insert(b.begin() + ptrdiff_t(off), 64, 0);
            for (uint32_t i = 1; i < rd32(b, kOffSectionCount); ++i)
                wr64(b, kHeaderSize + size_t(kDirectoryEntrySize) * i + 8,
                     rd64(b, kHeaderSize + size_t(kDirectoryEntrySize) * i + 8) + 64);
            wr64(b, kOffFileSize, b.size());
            rehashHeader(b);
            return b;
        }());
    add("nonzero_padding", E::kCorrupt, "a padding byte between two sections is 0x01", [&] {
        Bytes b = tiny;
        const size_t e = kHeaderSize + kDirectoryEntrySize;  // entry 1 (GSTK); TREE ends before it
        b[size_t(rd64(b, e + 8)) - 1] = 1;
        return b;
    }());
    add("section_past_end", E::kTruncated, "the last section's Section_Size runs 8 bytes past the end",
        header(tiny, [](Bytes& b) {
            const size_t e = kHeaderSize + size_t(kDirectoryEntrySize) * (rd32(b, kOffSectionCount) - 1);
            wr64(b, e + 16, rd64(b, e + 16) + 8);
        }));
    add("duplicate_section", E::kCorrupt, "two PALT sections",
        parts(tiny, [](FileModel& m) { m.sections.push_back(m.get(kSectionPalette)); }));
    add("unknown_required_section", E::kUnknownRequiredSection, "a section 'XREQ' marked required",
        parts(tiny, [](FileModel& m) { m.sections.push_back({sectionId("XREQ"), kSectionFlagRequired, {1, 2, 3}}); }));
    add("missing_required_section", E::kCorrupt, "no PALT section", parts(tiny, [](FileModel& m) {
            std::erase_if(m.sections, [](const Section& s) { return s.id == kSectionPalette; });
        }));
    add("tree_size_not_multiple", E::kCorrupt, "TREE is 4 bytes longer than a whole number of records",
        parts(tiny, [](FileModel& m) { append32(m.get(kSectionTree).bytes, 0); }));
    add("hdir_size_not_multiple", E::kCorrupt, "HDIR is 8 bytes longer than a whole number of records",
        parts(tiny, [](FileModel& m) { m.get(kSectionHfDirectory).bytes.resize(hdir(m).size() + 8, 0); }));
    add("hdat_size_not_multiple", E::kCorrupt, "HDAT size is not a multiple of 4",
        parts(tiny, [](FileModel& m) { m.get(kSectionHfData).bytes.resize(m.get(kSectionHfData).bytes.size() + 2, 0); }));

    // Tree (§6.1, §8.1, §11.2).
    {
        const uint32_t k = D.findNode([&](uint32_t n) { return n > 0 && D.node(n).firstChild; }, "interior, not root");
        add("tree_cycle_self", E::kTreeCycle, "node " + std::to_string(k) + " is its own first child",
            parts(deep, [&](FileModel& m) { setNode(m, k, k, D.node(k).firstInterval); }));
        const uint32_t a = k;
        const uint32_t b = D.findNode(
            [&](uint32_t n) {
                return D.node(n).firstChild && D.depths[n] == D.depths[a] &&
                       layout::childCount(D.rects[n]) == layout::childCount(D.rects[a]);
            },
            "interior at the same depth", a + 1);
        add("tree_shared_children", E::kTreeCycle,
            "nodes " + std::to_string(a) + " and " + std::to_string(b) + " have the same children",
            parts(deep, [&](FileModel& m) { setNode(m, b, D.node(a).firstChild, D.node(b).firstInterval); }));
        uint32_t lastInterior = 0;
        for (uint32_t n = 0; n < D.numNodes; ++n)
            if (D.node(n).firstChild) lastInterior = n;
        add("child_out_of_range", E::kCorrupt, "the children of the last interior node run past the last node",
            parts(deep, [&](FileModel& m) {
                setNode(m, lastInterior, D.numNodes - 1, D.node(lastInterior).firstInterval);
            }));
        const uint32_t single = D.findNode(
            [&](uint32_t n) { return !D.node(n).firstChild && D.rects[n].area() == 1 && n + 4 < D.numNodes; },
            "a 1 x 1 leaf");
        add("single_column_with_children", E::kCorrupt, "a 1 x 1 leaf given children",
            parts(deep, [&](FileModel& m) { setNode(m, single, D.numNodes - 4, D.node(single).firstInterval); }));
        add("unreachable_node", E::kCorrupt, "an extra node that no link reaches", parts(deep, [&](FileModel& m) {
                Bytes& t = m.get(kSectionTree).bytes;
                const Bytes sentinel(t.end() - 8, t.end());
                t.insert(t.end() - 8, sentinel.begin(), sentinel.end());
            }));
        add("tree_sentinel", E::kCorrupt, "the sentinel node's First_Child is 1",
            parts(deep, [&](FileModel& m) { setNode(m, D.numNodes, 1, uint32_t(D.q.intervalCount())); }));
        add("root_first_interval", E::kCorrupt, "node 0's First_Interval is 1",
            parts(deep, [&](FileModel& m) { setNode(m, 0, D.node(0).firstChild, 1); }));
        const uint32_t dec = D.findNode([&](uint32_t n) { return n >= 2 && D.node(n - 1).firstInterval >= 1; },
                                        "after a node with intervals");
        add("interval_range_decreasing", E::kCorrupt, "a node's First_Interval is below its predecessor's",
            parts(deep, [&](FileModel& m) {
                setNode(m, dec, D.node(dec).firstChild, D.node(dec - 1).firstInterval - 1);
            }));
    }
    // Gstacks and palette (§6.2, §6.5).
    {
        const uint32_t leaf = P.findNode(
            [&](uint32_t n) { return !P.node(n).firstChild && P.node(n + 1).firstInterval > P.node(n).firstInterval; },
            "a leaf with intervals");
        const uint32_t li = P.node(leaf).firstInterval;
        add("wildcard_in_leaf", E::kCorrupt, "an interval of a leaf is a wildcard",
            parts(base, [&](FileModel& m) { setInterval(m, li, layout::kWildcard, P.interval(li).top); }));
        const uint32_t palSize = uint32_t(P.q.sections().palette.size());
        add("palette_index_out_of_range", E::kCorrupt, "an Attr equal to the palette size",
            parts(base, [&](FileModel& m) { setInterval(m, 0, palSize, P.interval(0).top); }));
        add("heightfield_index_out_of_range", E::kCorrupt, "a Top that names the directory sentinel",
            parts(base, [&](FileModel& m) { setInterval(m, 0, P.interval(0).attr, P.numHf); }));
        add("palette_not_ascending", E::kCorrupt, "palette entries 0 and 1 swapped", parts(base, [&](FileModel& m) {
                Bytes& p = m.get(kSectionPalette).bytes;
                const uint32_t a = rd32(p, 0), b = rd32(p, 4);
                wr32(p, 0, b);
                wr32(p, 4, a);
            }));
        add("palette_value_too_large", E::kCorrupt, "a u8 file whose last palette entry is 256",
            parts(base, [&](FileModel& m) {
                Bytes& p = m.get(kSectionPalette).bytes;
                wr32(p, p.size() - 4, 256);
            }));
    }
    // Heightfields (§6.3, §6.4, §7).
    {
        const uint32_t rootHf = P.findHf(
            [&](uint32_t i) {
                for (uint32_t k = 0; k < P.node(1).firstInterval; ++k)
                    if (P.interval(k).top == i) return true;
                return false;
            },
            "referenced by the root");
        add("heightfield_depth_too_deep", E::kCorrupt, "a heightfield used by the root claims Depth = 1",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(rootHf) + 1] = 1; }));
        // A heightfield owned below the root, referenced from another subtree at its depth.
        const uint32_t deepHf = P.findHf([&](uint32_t i) { return P.hf(i).depth >= 1; }, "owned below the root");
        uint32_t ownerNode = 0;
        for (uint32_t n = 0; n < P.numNodes; ++n)
            for (uint32_t i = P.node(n).firstInterval; i < P.node(n + 1).firstInterval; ++i)
                if (P.interval(i).top == deepHf) ownerNode = P.ancestorAt(n, P.hf(deepHf).depth);
        const uint32_t other = P.findNode(
            [&](uint32_t n) {
                return P.depths[n] >= P.hf(deepHf).depth && P.ancestorAt(n, P.hf(deepHf).depth) != ownerNode &&
                       P.node(n + 1).firstInterval > P.node(n).firstInterval;
            },
            "in another subtree, with intervals");
        const uint32_t oi = P.node(other).firstInterval;
        add("heightfield_two_owners", E::kCorrupt, "a heightfield referenced from two subtrees at its depth",
            parts(base, [&](FileModel& m) { setInterval(m, oi, P.interval(oi).attr, deepHf); }));
        add("unreferenced_heightfield", E::kCorrupt, "a directory record that no interval refers to",
            parts(base, [&](FileModel& m) {
                Bytes& h = hdir(m);
                Bytes rec(16, 0);
                rec[0] = 1;                          // constant
                wr64(rec, 8, rd64(h, h.size() - 8));  // offset = data size
                h.insert(h.end() - 16, rec.begin(), rec.end());
            }));
        add("unknown_codec", E::kUnknownCodec, "heightfield 0 has Codec = 9",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(0)] = 9; }));
        add("codec_zero", E::kUnknownCodec, "heightfield 0 has Codec = 0",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(0)] = 0; }));
        const uint32_t raw = P.findHf([&](uint32_t i) { return P.hf(i).codec == 2; }, "raw16");
        const uint32_t mid = P.findHf([&](uint32_t i) { return i >= 1 && P.hf(i - 1).codec == 2; }, "after a raw16");
        add("heightfield_payload_size", E::kCorrupt, "a raw16 payload 4 bytes longer than its rectangle needs",
            parts(base, [&](FileModel& m) { wr64(hdir(m), hfAt(mid) + 8, P.hf(mid).offset + 4); }));
        add("heightfield_offset_unaligned", E::kCorrupt, "a payload Offset that is not a multiple of 4",
            parts(base, [&](FileModel& m) { wr64(hdir(m), hfAt(mid) + 8, P.hf(mid).offset + 2); }));
        add("heightfield_first_offset", E::kCorrupt, "heightfield 0 has Offset = 4: HDAT bytes [0, 4) in no payload",
            parts(base, [&](FileModel& m) { wr64(hdir(m), hfAt(0) + 8, 4); }));
        add("heightfield_flags", E::kCorrupt, "a heightfield record with Flags = 1 (reserved)",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(raw) + 3] = 1; }));
        add("heightfield_sentinel", E::kCorrupt, "the directory sentinel has Codec = 2",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(P.numHf)] = 2; }));
        add("raw16_param", E::kCorrupt, "a raw16 record with Param = 3",
            parts(base, [&](FileModel& m) { hdir(m)[hfAt(raw) + 2] = 3; }));
        add("raw16_overflow", E::kCorrupt, "a raw16 Base so large that Base + sample exceeds 2^32 - 1",
            parts(base, [&](FileModel& m) { wr32(hdir(m), hfAt(raw) + 4, 0xFFFFFFFFu); }));
        const uint32_t odd = P.findHf([&](uint32_t i) { return P.hf(i).codec == 2 && P.area(i) % 2; },
                                      "raw16 over an odd number of columns");
        add("raw16_padding", E::kCorrupt, "the 2 padding bytes of a raw16 payload are not zero",
            parts(base, [&](FileModel& m) {
                m.get(kSectionHfData).bytes[size_t(P.hf(odd + 1).offset) - 1] = 0x80;
            }));
        const uint32_t r32 = T.findHf([&](uint32_t i) { return T.hf(i).codec == 3; }, "raw32");
        add("raw32_base", E::kCorrupt, "a raw32 record with Base = 1",
            parts(tall, [&](FileModel& m) { wr32(hdir(m), hfAt(r32) + 4, 1); }));
    }
    // Optional sections (§6.6-§6.8).
    {
        auto withAttr = [&](const Bytes& attr) {
            return parts(base, [&](FileModel& m) { m.get(kSectionAttributes).bytes = attr; });
        };
        add("attr_value_too_large", E::kCorrupt, "a u8 file whose attribute entry has Value = 256",
            withAttr(AttrWriter().u32(1).u32(256).rgba().str("x").u32(0).b));
        add("attr_not_ascending", E::kCorrupt, "two attribute entries with the same Value",
            withAttr(AttrWriter().u32(2).u32(3).rgba().str("a").u32(0).u32(3).rgba().str("b").u32(0).b));
        add("attr_count_too_large", E::kCorrupt, "Entry_Count = 1000 in a 32-byte section",
            withAttr(AttrWriter().u32(1000).u32(1).rgba().str("abcdefgh").u32(0).b));
        add("attr_string_too_long", E::kCorrupt, "a Name whose length runs past the section",
            withAttr(AttrWriter().u32(1).u32(1).rgba().str("abcd", 1000).u32(0).b));
        add("attr_truncated_entry", E::kTruncated, "the second entry ends inside its RGBA field", [&] {
            Bytes b = AttrWriter().u32(2).u32(1).rgba().str("0123456789").u32(0).u32(2).b;
            b.push_back(0xFF);
            b.push_back(0xFF);
            return withAttr(b);
        }());
        add("attr_trailing_bytes", E::kCorrupt, "4 bytes after the last attribute entry (version 1.0)",
            withAttr(AttrWriter().u32(1).u32(1).rgba().str("a").u32(0).u32(0).b));
        const size_t kVertical = 16 * 8 + 4;  // GEOR: matrix, Epsg_Code, then Vertical_Axis
        add("geor_vertical_axis", E::kCorrupt, "Vertical_Axis = 2",
            parts(base, [&](FileModel& m) { m.get(kSectionGeoref).bytes[kVertical] = 2; }));
        add("geor_reserved", E::kCorrupt, "a reserved GEOR byte is 1",
            parts(base, [&](FileModel& m) { m.get(kSectionGeoref).bytes[kVertical + 1] = 1; }));
        add("geor_last_row", E::kCorrupt, "the last row of Voxel_To_Crs is (0, 0, 1, 1)",
            parts(base, [&](FileModel& m) {
                const double one = 1.0;
                uint64_t bits;
                std::memcpy(&bits, &one, 8);
                wr64(m.get(kSectionGeoref).bytes, 14 * 8, bits);
            }));
        add("geor_not_finite", E::kCorrupt, "a Voxel_To_Crs entry is NaN", parts(base, [&](FileModel& m) {
                const double nan = std::numeric_limits<double>::quiet_NaN();
                uint64_t bits;
                std::memcpy(&bits, &nan, 8);
                wr64(m.get(kSectionGeoref).bytes, 3 * 8, bits);
            }));
        add("geor_truncated", E::kTruncated, "a GEOR section of 100 bytes (the matrix needs 128)",
            parts(base, [&](FileModel& m) { m.get(kSectionGeoref).bytes.resize(100); }));
    }
    // The invariant (§10): found by full validation only.
    {
        uint32_t a = 0;
        const uint32_t rootEnd = P.node(1).firstInterval;
        while (a + 1 < rootEnd && P.interval(a).top == P.interval(a + 1).top) ++a;
        if (a + 1 >= rootEnd) throw std::runtime_error("no two different root tops");
        add("tops_decreasing", E::kInvariantViolation, "the tops of two root intervals swapped",
            parts(base, [&](FileModel& m) {
                setInterval(m, a, P.interval(a).attr, P.interval(a + 1).top);
                setInterval(m, a + 1, P.interval(a + 1).attr, P.interval(a).top);
            }));
        const uint32_t lastRoot = rootEnd - 1;
        const uint32_t d = P.q.dims().d;
        if (P.interval(lastRoot).top != (layout::kInlineTop | d)) throw std::runtime_error("root does not end at d");
        add("top_above_depth", E::kInvariantViolation, "the root's last top is d + 1",
            parts(base, [&](FileModel& m) {
                setInterval(m, lastRoot, P.interval(lastRoot).attr, layout::kInlineTop | (d + 1));
            }));
        add("column_not_covered", E::kInvariantViolation, "the root's last top is d - 1",
            parts(base, [&](FileModel& m) {
                setInterval(m, lastRoot, P.interval(lastRoot).attr, layout::kInlineTop | (d - 1));
            }));
    }
    return out;
}

// --- output -----------------------------------------------------------------------------

void checkValid(const Valid& v) {
    ReadOptions ro;
    ro.checkInvariant = true;
    QuadStack q = orThrow(readMemory(v.bytes, ro), v.name);
    Volume back = orThrow(q.decode(1), v.name + " decode");
    if (firstDifference(v.volume.view(), back.view())) throw std::runtime_error(v.name + ": decode differs");
}

void checkInvalid(const Invalid& v) {
    ReadOptions ro;
    ro.checkInvariant = true;
    auto r = readMemory(v.bytes, ro);
    const ErrorCode got = r ? ErrorCode::kOk : r.status().code();
    if (got != v.code)
        throw std::runtime_error(v.name + ": expected " + std::string(errorCodeName(v.code)) + ", got " +
                                 (r ? std::string("success") : r.status().toString()));
}

int writeAll(const fs::path& dir) {
    fs::create_directories(dir / "invalid");
    const auto valid = validVectors();
    std::ostringstream manifest;
    manifest << "# Valid QuadStack test vectors (format-spec/vectors/README.md).\n"
                "# file width height depth type sha256-of-decoded-volume description\n";
    for (const Valid& v : valid) {
        checkValid(v);
        writeBytes(dir / v.name, v.bytes);
        const Dims& d = v.volume.dims();
        const std::string hash = sha256Hex(v.volume.data(), v.volume.byteSize());
        if (hash.empty()) throw std::runtime_error("SHA-256 failed");
        manifest << v.name << ' ' << d.w << ' ' << d.h << ' ' << d.d << ' ' << attrTypeName(v.volume.type()) << ' '
                 << hash << ' ' << v.description << '\n';
    }
    const std::string m = manifest.str();
    writeBytes(dir / "MANIFEST", Bytes(m.begin(), m.end()));

    std::ostringstream bad;
    bad << "# Invalid QuadStack test vectors: a reader must reject each with the given\n"
           "# error code (format-spec/quadstack-format.md section 12).\n"
           "# file code code-name description\n";
    const auto invalid = invalidVectors(valid);
    for (const Invalid& v : invalid) {
        checkInvalid(v);
        writeBytes(dir / "invalid" / v.name, v.bytes);
        bad << v.name << ' ' << int(v.code) << ' ' << errorCodeName(v.code) << ' ' << v.description << '\n';
    }
    const std::string b = bad.str();
    writeBytes(dir / "invalid" / "MANIFEST", Bytes(b.begin(), b.end()));
    std::cout << "wrote " << valid.size() << " valid and " << invalid.size() << " invalid vectors with their manifests to "
              << dir.string() << "\n";
    return 0;
}

}  // namespace

}  // namespace qs::vectors

int main(int argc, char** argv) {
    using namespace qs::vectors;
    try {
        if (argc == 3 && std::string(argv[1]) == "--hexdump") {
            std::cout << annotatedHexDump(readBytes(argv[2]));
            return 0;
        }
        if (argc == 2 && argv[1][0] != '-') return writeAll(argv[1]);
        std::cerr << "usage: qs_make_vectors OUT_DIR | qs_make_vectors --hexdump FILE\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "qs_make_vectors: " << e.what() << "\n";
        return 1;
    }
}
