// qs_make_vectors: regenerates the test vectors of format-spec/vectors (the valid files
// with the SHA-256 of their decoded volume, the invalid files with the error code a
// reader must report) and prints the annotated hex dump that closes the specification.
//
//   qs_make_vectors OUT_DIR          writes OUT_DIR/*.qs, OUT_DIR/MANIFEST, OUT_DIR/SAMPLES,
//                                    OUT_DIR/invalid/*.qs, OUT_DIR/invalid/MANIFEST
//   qs_make_vectors --hexdump FILE   prints the annotated hex dump of FILE
//
// The vectors are kept forever: run this only to add vectors on purpose (see
// format-spec/vectors/README.md); a valid file OUT_DIR already holds is read, not rebuilt.
// Valid files come from the builder with the raw codecs (codecs 1-3 of the spec), the block
// codec (codec 4, codec-block.md) or the encoder's choice, some with a MIPS section
// (mipmaps.md). Invalid files are valid ones with exactly one defect: parts
// are edited (file_model.h) and emitted with the canonical layout and fresh checksums,
// unless the defect is about the layout or a checksum. Before writing, every file is
// checked against libqs: valid ones load with full validation and decode to the source
// volume, invalid ones fail with the stated code.
#include <lzma.h>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>

#include "file_model.h"
#include "hexdump.h"
#include "qs/detail/brick_codec.h"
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
    Volume volume;  // variable 0's voxels (what a reader that picks no variable decodes)
    Bytes bytes;
    // A file of several variables (§15.2): every variable, in order, with its name (the
    // VARIABLES manifest gives each one's hash).
    std::vector<std::pair<std::string, Volume>> variables = {};
};

BuildOptions rawCodecs() {
    BuildOptions o;
    o.threads = 1;
    o.heightfields.codec = CodecChoice::kRaw;
    o.brickLeaves = false;  // the 1.0 vectors; brick leaves (format 1.1) where asked for
    return o;
}

// A volume whose left half is not layered, its right half and its bottom are: the
// builder puts brick leaves in the left quadrants (rectangles 23 x 14 and 23 x 13 at
// y0 = 14, z range [6, 20)); the first one's 4 x 4 x 4 blocks are of every kind of the brick codec
// (codec-brick.md) in palette indices 0 .. 99 (all present, so indices equal values):
// full-range noise (min delta), a plane (gradient), two layers per block (Haar), and one
// value: 5 (constant, inline) and 95 > 62 (constant with the value in the payload).
Volume brickKindsVolume() {
    const Dims d{45, 27, 20};
    Volume v = Volume::create({d, AttrType::kU8, std::nullopt}).value();
    Lcg rng{7};
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                uint32_t value;
                if (z < 6) value = 99;
                else if (x >= 23) value = 40 + z % 3;                           // thin flat layers
                else if (y >= 14) value = rng.next(60);                         // noise
                else if (y < 4) value = rng.next(100);                          // noise
                else if (y < 8) value = x + 2 * (y - 4) + 3 * (z - 6);          // a plane
                else if (y < 12) value = (z - 6) % 4 < 2 ? 10 : 90;             // two layers in every block
                else value = z < 14 ? 95 : 5;                                   // constants
                v.set(x, y, z, value);
            }
    for (uint32_t i = 0; i < 100; ++i) v.set(i % 23, i / 23 % 4, 6, i);  // every value 0 .. 99 in the noise
    return v;
}

// The builder with brick leaves on (format 1.1, Brick_Intervals).
BuildOptions brickLeaves() {
    BuildOptions o = rawCodecs();
    o.brickLeaves = true;
    return o;
}

// The first brick whose payload is in `layout` (codec-brick.md "Payload"), as its index;
// throws where the file has none.
uint32_t brickInLayout(const Bytes& bytes, detail::brick::PayloadLayout layout) {
    const QuadStack q = orThrow(readMemory(bytes), "brick vector");
    const auto& s = q.sections();
    for (uint32_t k = 0; k < q.brickCount(); ++k)
        if (s.brickData[size_t(s.bricks[k].offset) + 9] == uint8_t(layout)) return k;
    throw std::runtime_error("no brick in layout " + std::to_string(int(layout)));
}

// A checkerboard of two values in 2 x 2 x 2 cubes: every whole 4 x 4 x 4 block the same.
Volume checkerVolume(Dims d, AttrType type) {
    Volume v = Volume::create({d, type, std::nullopt}).value();
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) v.set(x, y, z, (x / 2 + y / 2 + z / 2) % 2 ? 1000 : 3);
    return v;
}

// Columns of long runs whose boundaries no neighbour shares (an integer hash per column
// shifts them): stacks cannot share them, blocks mix them, column runs (Layout 3) hold them.
Volume columnRunsVolume(Dims d, AttrType type, uint32_t values) {
    Volume v = Volume::create({d, type, std::nullopt}).value();
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                const uint32_t shift = uint32_t((uint64_t(x) * 2654435761u ^ uint64_t(y) * 40503u) % 29);
                v.set(x, y, z, (z + shift) / 7 % values * 37);
            }
    return v;
}

QuadStack build(const Volume& v, const BuildOptions& o = rawCodecs()) {
    return orThrow(buildQuadStack(v.view(), o), "build");
}

// The block codec (codec 4) with a forced block size (0: the encoder picks per heightfield).
BuildOptions blockCodec(uint32_t blockSize) {
    BuildOptions o = rawCodecs();
    o.heightfields.codec = CodecChoice::kBlock;
    o.heightfields.blockSize = blockSize;
    return o;
}

// The Rice codec (codec 5, codec-rice.md, format 1.1) with a forced block size, or the
// encoder's choice among every codec (best).
BuildOptions riceCodec(uint32_t blockSize) {
    BuildOptions o = rawCodecs();
    o.heightfields.codec = CodecChoice::kRice;
    o.heightfields.blockSize = blockSize;
    return o;
}
BuildOptions bestCodecs() {
    BuildOptions o = rawCodecs();
    o.heightfields.codec = CodecChoice::kBest;
    return o;
}

BuildOptions autoCodecs() {
    BuildOptions o = rawCodecs();
    o.heightfields.codec = CodecChoice::kAuto;
    return o;
}

// q with its MIPS section built (format-spec/mipmaps.md), the finest level 2^firstLevel.
QuadStack withMipmaps(QuadStack q, uint32_t firstLevel) {
    MipmapOptions mo;
    mo.firstLevel = firstLevel;
    mo.threads = 1;
    q.setMipmaps(orThrow(buildMipmaps(q, mo), "mipmaps"));
    return q;
}

Bytes bytesOf(const QuadStack& q, const WriteOptions& wo = {}) { return orThrow(serialize(q, wo), "serialize"); }

// The content of a compressed section (quadstack-format.md §15.5): its 16-byte header, then
// a raw LZMA2 stream.
Bytes lzmaDecode(const Bytes& stored) {
    const uint64_t size = rd64(stored, 8);
    lzma_options_lzma opt{};
    opt.dict_size = rd32(stored, 4);
    lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
    Bytes out(static_cast<size_t>(size));
    size_t inPos = 16, outPos = 0;
    if (lzma_raw_buffer_decode(filters, nullptr, stored.data(), &inPos, stored.size(), out.data(), &outPos,
                               out.size()) != LZMA_OK ||
        outPos != size)
        throw std::runtime_error("a compressed section does not decode");
    return out;
}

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

// Two boundaries that are flat over half of the plane and vary over the other half: block
// heightfields with constant blocks (residual width 0) next to varying ones.
Volume constantBlocksVolume() {
    Volume v = Volume::create({{40, 24, 32}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < 24; ++y)
        for (uint32_t x = 0; x < 40; ++x) {
            const uint32_t b1 = x < 20 ? 8 : 8 + (x * 7 + y * 3) % 11;
            const uint32_t b2 = y < 12 ? 22 : 22 + (x + y) % 5;
            for (uint32_t z = 0; z < 32; ++z) v.set(x, y, z, z < b1 ? 1 : z < b2 ? 2 : 3);
        }
    return v;
}

// One boundary at independent random heights in [1, 2999]: wide residuals (11-12 bits)
// and a range above 255 (two-byte mipmap values).
Volume wideResidualVolume() {
    Volume v = Volume::create({{13, 11, 3000}, AttrType::kU16, std::nullopt}).value();
    Lcg rng{77};
    for (uint32_t y = 0; y < 11; ++y)
        for (uint32_t x = 0; x < 13; ++x) {
            const uint32_t b = 1 + rng.next(2999);
            for (uint32_t z = 0; z < 3000; ++z) v.set(x, y, z, z < b ? 1000 : 2000);
        }
    return v;
}

// Whether `b` is `a` with run tops moved by at most e voxels: every voxel of b holds a
// value that a has in the same column within e voxels of it.
bool topsWithin(const Volume& a, const Volume& b, uint32_t e) {
    const Dims& d = a.dims();
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x)
            for (uint32_t z = 0; z < d.d; ++z) {
                bool near = false;
                for (uint32_t k = z > e ? z - e : 0; k <= std::min(d.d - 1, z + e) && !near; ++k)
                    near = a.at(x, y, k) == b.at(x, y, z);
                if (!near) return false;
            }
    return true;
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

// Two variables on one 24 x 20 x 16 grid, as a voxel model of stratigraphic units and
// lithoclasses holds them: "strat" (u16, nodata 0 above the surface, an attribute table)
// and "lithok" (u8, classes that change inside a unit), with a MIPS section on lithok's
// tree and a shared georeference and metadata.
std::vector<std::pair<std::string, Volume>> twoVariables() {
    const Volume strat0 = layered({{24, 20, 16}, AttrType::kU16, 5, 17, true, true});
    Volume strat = Volume::create({strat0.dims(), AttrType::kU16, 0u}).value();
    Volume lithok = Volume::create({strat0.dims(), AttrType::kU8, std::nullopt}).value();
    const Dims d = strat0.dims();
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                const uint32_t s = strat0.at(x, y, z);
                strat.set(x, y, z, s);
                lithok.set(x, y, z, s == 0 ? 0 : 1 + (s / 1000 * 3 + (z + x / 6) / 3 % 3) % 9);
            }
    std::vector<std::pair<std::string, Volume>> out;
    out.emplace_back("strat", std::move(strat));
    out.emplace_back("lithok", std::move(lithok));
    return out;
}

Dataset twoVariableDataset(const std::vector<std::pair<std::string, Volume>>& vars) {
    Dataset ds;
    for (const auto& [name, v] : vars) {
        Variable var;
        var.name = name;
        var.units = name == "lithok" ? "1" : "";
        var.data = build(v, blockCodec(4));
        ds.variables.push_back(std::move(var));
    }
    ds.variables[0].data.setAttributes(sampleAttributes(AttrType::kU16));
    ds.variables[1].data = withMipmaps(std::move(ds.variables[1].data), 1);
    ds.georef = sampleGeoref();
    ds.metadata = kMetadata;
    return ds;
}

// A valid vector that `dir` already holds keeps its bytes (vectors are kept forever, and
// the builder's output may have changed since it was written); checkValid() still checks
// that it decodes to its source volume. Only new vectors take the bytes built here.
std::vector<Valid> validVectors(const fs::path& dir) {
    std::vector<Valid> out;
    auto add = [&](std::string name, std::string description, Volume v, Bytes bytes) {
        if (fs::exists(dir / name)) bytes = readBytes(dir / name);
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
    // Codec 4 (block, codec-block.md): each block size, constant blocks, wide residuals,
    // the encoder's own choice among every codec, and quantised (lossy) codes.
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        add("block4_layered_37x29x24_u8.qs", "codec 4 with 4 x 4 blocks", v, bytesOf(build(v, blockCodec(4))));
    }
    {
        Volume v = layered({{64, 64, 32}, AttrType::kU16, 8, 3, false, true});
        add("block8_layered_64x64x32_u16.qs", "codec 4 with 8 x 8 blocks", v, bytesOf(build(v, blockCodec(8))));
    }
    {
        Volume v = layered({{70, 50, 48}, AttrType::kU8, 5, 21, true, true});
        add("block16_layered_70x50x48_u8.qs", "codec 4 with 16 x 16 blocks, partial blocks at the borders", v,
            bytesOf(build(v, blockCodec(16))));
    }
    {
        Volume v = constantBlocksVolume();
        add("block_constant_blocks_40x24x32_u8.qs", "codec 4 heightfields with constant blocks (width 0)", v,
            bytesOf(build(v, blockCodec(8))));
    }
    {
        Volume v = wideResidualVolume();
        add("block_wide_residuals_13x11x3000_u16.qs", "codec 4 with random heights: residuals of 11 and 12 bits", v,
            bytesOf(build(v, blockCodec(4))));
    }
    {
        Volume v = layered({{48, 40, 40}, AttrType::kU8, 7, 5, true, true});
        add("auto_codecs_48x40x40_u8.qs", "the encoder's choice per heightfield among codecs 2-4 and block sizes", v,
            bytesOf(build(v, autoCodecs())));
    }
    {
        // A lossy build: tops on the grid of step 2E + 1, stored as quantised codes
        // (Quantized = 1). The expected volume is what the file decodes to.
        Volume src = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        BuildOptions o = blockCodec(0);
        o.lossy.maxError = 2;
        const std::string name = "lossy_block_quantized_37x29x24_u8.qs";
        const Bytes bytes = fs::exists(dir / name) ? readBytes(dir / name) : bytesOf(build(src, o));
        Volume v = orThrow(orThrow(readMemory(bytes), name).decode(1), name);
        if (!topsWithin(src, v, o.lossy.maxError)) throw std::runtime_error(name + ": tops moved too far");
        add(name, "codec 4 with quantised codes (Step and Top words), --max-error 2", v, bytes);
    }
    // The optional MIPS section (mipmaps.md): 1-, 2- and 4-byte values, first levels 0-2,
    // and the all-zero entry of a constant record.
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        add("mips_layered_37x29x24_u8.qs", "a MIPS section (first level 2, one-byte values) over block heightfields",
            v, bytesOf(withMipmaps(build(v, blockCodec(4)), 2)));
    }
    {
        Volume v = wideResidualVolume();
        add("mips_level0_13x11x3000_u16.qs", "a MIPS section from level 0 with two-byte values", v,
            bytesOf(withMipmaps(build(v, blockCodec(4)), 0)));
    }
    {
        Volume v = tallVolume();
        add("mips_raw32_3x2x70000_u8.qs", "a MIPS section with four-byte values over a raw32 heightfield", v,
            bytesOf(withMipmaps(build(v), 1)));
    }
    {
        Volume v = tinyVolume();
        QuadStack q = orThrow(readMemory(out[1].bytes), "constant codec vector");
        add("mips_constant_codec_3x2x4_u8.qs", "a MIPS section with the all-zero entry of a constant (codec 1) record",
            v, bytesOf(withMipmaps(std::move(q), 0)));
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
    // Format 1.1, codec 5 (Rice, codec-rice.md) behind FEAT bit Codec_5: each block size,
    // partial blocks, wide residuals, the encoder's choice among every codec, quantised
    // codes and a MIPS section over Rice heightfields.
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        add("rice4_layered_37x29x24_u8.qs", "format 1.1: codec 5 (Rice) with 4 x 4 blocks, FEAT Codec_5", v,
            bytesOf(build(v, riceCodec(4))));
    }
    {
        Volume v = layered({{64, 64, 32}, AttrType::kU16, 8, 3, false, true});
        add("rice8_layered_64x64x32_u16.qs", "format 1.1: codec 5 with 8 x 8 blocks", v, bytesOf(build(v, riceCodec(8))));
    }
    {
        Volume v = layered({{70, 50, 48}, AttrType::kU8, 5, 21, true, true});
        add("rice16_layered_70x50x48_u8.qs", "format 1.1: codec 5 with 16 x 16 blocks, partial blocks at the borders",
            v, bytesOf(build(v, riceCodec(16))));
    }
    // Format 1.1, compact storage (quadstack-format.md §15.4, §15.5): codec 6 heightfields in
    // LZMA2-compressed sections, codec 6 alone, compression alone, and bricks compressed.
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        QuadStack q = build(v, BuildOptions{});
        q.setAttributes(sampleAttributes(AttrType::kU8));
        q.setGeoref(sampleGeoref());
        WriteOptions wo;
        wo.storage = WriteOptions::Storage::kCompact;
        wo.threads = 1;
        add("compact_layered_37x29x24_u8.qs",
            "format 1.1: codec 6 heightfields (Codec_6) in LZMA2-compressed sections (Compressed_Sections)", v,
            bytesOf(withMipmaps(std::move(q), 2), wo));
    }
    {
        // The compact file with every section decompressed (liblzma) and FEAT bit 8 cleared.
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        FileModel m = parseModel(out.back().bytes);
        for (Section& s : m.sections) {
            if (!(s.flags & 2u)) continue;
            s.bytes = lzmaDecode(s.bytes);
            s.flags &= ~2u;
        }
        m.get(kSectionFeatures).bytes[1] &= uint8_t(~1u);
        add("codec6_layered_37x29x24_u8.qs", "format 1.1: codec 6 heightfields in a plain HDAT (Codec_6 only)", v,
            emit(m));
    }
    {
        // Sections compressed in parts of 4096 bytes: one LZMA2 stream with a dictionary
        // reset at the start of each part.
        Volume v = layered({{96, 80, 40}, AttrType::kU8, 7, 5, true, true});
        WriteOptions wo;
        wo.storage = WriteOptions::Storage::kCompact;
        wo.compressionPartBytes = 4096;
        wo.threads = 1;
        add("compact_parts_96x80x40_u8.qs",
            "format 1.1: compressed sections whose LZMA2 streams reset the dictionary every 4096 bytes (parts)", v,
            bytesOf(build(v, BuildOptions{}), wo));
    }
    {
        Volume v = tallVolume();
        WriteOptions wo;
        wo.storage = WriteOptions::Storage::kCompact;
        wo.residualHeightfields = false;
        wo.threads = 1;
        add("compressed_raw32_3x2x70000_u8.qs",
            "format 1.1: compressed sections (Compressed_Sections only) over a raw32 heightfield", v,
            bytesOf(build(v), wo));
    }
    {
        Volume v = brickKindsVolume();
        WriteOptions wo;
        wo.storage = WriteOptions::Storage::kCompact;
        wo.threads = 1;
        add("compact_bricks_45x27x20_u8.qs",
            "format 1.1: brick leaves in their storage form (packed, whole bytes) with BDIR and BDAT compressed, codec 6",
            v, bytesOf(build(v, brickLeaves()), wo));
    }
    // Format 1.1, brick intervals (quadstack-format.md §15.3, codec-brick.md): the builder's
    // brick leaves over a plane that is not a power of two, with every kind of block.
    {
        Volume v = brickKindsVolume();
        add("bricks_kinds_45x27x20_u8.qs", "format 1.1: brick leaves (FEAT Brick_Intervals) with every kind of block", v,
            bytesOf(build(v, brickLeaves())));
    }
    {
        Volume v = noise({29, 23, 17}, AttrType::kU16, 700, 3);
        add("bricks_noise_29x23x17_u16.qs", "format 1.1: brick leaves over a noise volume of 700 values (u16)", v,
            bytesOf(build(v, brickLeaves())));
    }
    // Format 1.1, the payload layouts of codec-brick.md beside the blocks: packed values
    // (noise over every value) and the block dictionary (one block repeated).
    {
        Volume v = noise({29, 23, 17}, AttrType::kU8, 256, 5);
        add("bricks_packed_29x23x17_u8.qs", "format 1.1: brick leaves in the packed layout (Layout 1), noise over 256 values", v,
            bytesOf(build(v, brickLeaves())));
        brickInLayout(out.back().bytes, detail::brick::PayloadLayout::kPacked);
    }
    {
        Volume v = noise({21, 19, 13}, AttrType::kU32, 1000, 11);
        add("bricks_packed_21x19x13_u32.qs", "format 1.1: brick leaves in the packed layout, 10 bits per u32 value", v,
            bytesOf(build(v, brickLeaves())));
        brickInLayout(out.back().bytes, detail::brick::PayloadLayout::kPacked);
    }
    {
        Volume v = checkerVolume({37, 29, 19}, AttrType::kU16);
        add("bricks_dictionary_37x29x19_u16.qs",
            "format 1.1: brick leaves in the block dictionary layout (Layout 2), a checkerboard of 2-voxel cubes", v,
            bytesOf(build(v, brickLeaves())));
        brickInLayout(out.back().bytes, detail::brick::PayloadLayout::kDictionary);
    }
    {
        Volume v = columnRunsVolume({31, 27, 40}, AttrType::kU16, 6);
        add("bricks_column_runs_31x27x40_u16.qs",
            "format 1.1: brick leaves in the column-runs layout (Layout 3), runs of 7 along z shifted per column", v,
            bytesOf(build(v, brickLeaves())));
        brickInLayout(out.back().bytes, detail::brick::PayloadLayout::kColumnRuns);
    }
    {
        Volume v = constantBlocksVolume();
        add("rice_constant_blocks_40x24x32_u8.qs", "format 1.1: codec 5 with zero blocks (K = 33)", v,
            bytesOf(build(v, riceCodec(8))));
    }
    {
        Volume v = wideResidualVolume();
        add("rice_wide_residuals_13x11x3000_u16.qs", "format 1.1: codec 5 with random heights (large K)", v,
            bytesOf(build(v, riceCodec(4))));
    }
    {
        Volume v = layered({{48, 40, 40}, AttrType::kU8, 7, 5, true, true});
        add("best_codecs_48x40x40_u8.qs", "format 1.1: the encoder's choice per heightfield among codecs 2-5", v,
            bytesOf(build(v, bestCodecs())));
    }
    {
        Volume src = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        BuildOptions o = riceCodec(0);
        o.lossy.maxError = 2;
        const std::string name = "lossy_rice_quantized_37x29x24_u8.qs";
        const Bytes bytes = fs::exists(dir / name) ? readBytes(dir / name) : bytesOf(build(src, o));
        Volume v = orThrow(orThrow(readMemory(bytes), name).decode(1), name);
        if (!topsWithin(src, v, o.lossy.maxError)) throw std::runtime_error(name + ": tops moved too far");
        add(name, "format 1.1: codec 5 with quantised codes (Step and Top words), --max-error 2", v, bytes);
    }
    {
        Volume v = layered({{37, 29, 24}, AttrType::kU8, 6, 11, true, true});
        add("mips_rice_37x29x24_u8.qs", "format 1.1: a MIPS section (first level 1) over codec 5 heightfields", v,
            bytesOf(withMipmaps(build(v, riceCodec(4)), 1)));
    }
    {
        // Format 1.1, feature Variables (§15.2): two variables of different types, each
        // its own tree (Tree_Index 0 and 1), VARS, ATTR on tree 0, MIPS on tree 1.
        auto vars = twoVariables();
        add("variables_strat_lithok_24x20x16_u16_u8.qs",
            "format 1.1: two variables (u16 strat with nodata and ATTR, u8 lithok with MIPS), VARS", vars[0].second,
            orThrow(serialize(twoVariableDataset(vars)), "serialize dataset"));
        out.back().variables = std::move(vars);
    }
    return out;
}

// --- sampled vectors ------------------------------------------------------------------
//
// Valid files whose plane is too large to decode whole: the SAMPLES manifest gives
// voxel values at chosen positions instead of the SHA-256 of the volume.

struct Sample {
    uint32_t x, y, z, value;
};

struct Sampled {
    std::string name, description;
    Dims dims;
    AttrType type;
    std::vector<Sample> samples;
    Bytes bytes;
};

std::vector<Sampled> sampledVectors(const fs::path& dir) {
    std::vector<Sampled> out;
    auto add = [&](Sampled v) {
        if (fs::exists(dir / v.name)) v.bytes = readBytes(dir / v.name);
        out.push_back(std::move(v));
    };
    {
        // Width 2^32 - 1: the root splits into x in [0, 2^31) and [2^31, 2^32 - 1), the low
        // half ceil(w / 2) = 2^31 wide (spec 8.1), where (w + 1) / 2 in 32 bits is 0. The tree
        // of a 2 x 1 x 2 volume (a wildcard over two leaves, inline tops) fits any width:
        // only Width changes.
        Volume v = Volume::create({{2, 1, 2}, AttrType::kU8, std::nullopt}).value();
        for (uint32_t z = 0; z < 2; ++z) v.set(0, 0, z, 1), v.set(1, 0, z, 2);
        FileModel m = parseModel(bytesOf(build(v)));
        wr32(m.header, kOffWidth, 0xFFFFFFFFu);
        Sampled s{"wide_4294967295x1x2_u8.qs",
                  "width 2^32 - 1: ceil(w / 2) in 64 bits, the low child is 2^31 columns wide",
                  {0xFFFFFFFFu, 1, 2},
                  AttrType::kU8,
                  {{0, 0, 0, 1}, {2147483647u, 0, 1, 1}, {2147483648u, 0, 0, 2}, {4294967294u, 0, 1, 2}},
                  emit(m)};
        add(std::move(s));
    }
    return out;
}

void checkSampled(const Sampled& v) {
    ReadOptions ro;
    ro.checkInvariant = true;
    QuadStack q = orThrow(readMemory(v.bytes, ro), v.name);
    if (q.dims() != v.dims || q.type() != v.type) throw std::runtime_error(v.name + ": dimensions or type differ");
    for (const Sample& p : v.samples) {
        const uint32_t got = orThrow(q.sample(p.x, p.y, p.z), v.name + " sample");
        if (got != p.value)
            throw std::runtime_error(v.name + ": voxel (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " +
                                     std::to_string(p.z) + ") is " + std::to_string(got) + ", expected " +
                                     std::to_string(p.value));
    }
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

// Removes n bytes at HDAT offset `at` (inside the payload of a record) and moves the Offset
// of every later record, the sentinel included, down by n.
void removeHdat(FileModel& m, uint64_t at, uint64_t n) {
    Bytes& d = m.get(kSectionHfData).bytes;
    d.erase(d.begin() + ptrdiff_t(at), d.begin() + ptrdiff_t(at + n));
    Bytes& h = hdir(m);
    for (size_t r = 0; r < h.size(); r += 16)
        if (rd64(h, r + 8) > at) wr64(h, r + 8, rd64(h, r + 8) - n);
}

// The header of a block payload (codec-block.md "Header") and where its group records are.
struct BlockPayload {
    uint64_t at = 0, size = 0;  // in HDAT
    uint32_t info = 0, baseBits = 0, widthBits = 0, prefixBits = 0, groupLog2 = 0, anchors = 0, quantized = 0;
    uint32_t headerWords = 0, groupStride = 0, descBits = 0, rowStride = 0;

    BlockPayload(const Parts& p, uint32_t record) {
        const Bytes hdat(p.q.sections().heightfieldData.begin(), p.q.sections().heightfieldData.end());
        at = p.hf(record).offset;
        size = p.hf(record + 1).offset - at;
        info = rd32(hdat, size_t(at));
        baseBits = info & 63, widthBits = info >> 6 & 7, prefixBits = info >> 9 & 15, groupLog2 = info >> 13 & 7;
        anchors = info >> 16 & 1, quantized = info >> 17 & 1;
        headerWords = 5 + 2 * quantized;
        rowStride = rd32(hdat, size_t(at) + 12);
        groupStride = rd32(hdat, size_t(at) + 16) & 0xFFFF;
        descBits = rd32(hdat, size_t(at) + 16) >> 16;
        anchorOffset = rd32(hdat, size_t(at) + 8);
    }
    uint64_t anchorOffset = 0;  // word index
    size_t word(uint64_t i) const { return size_t(at + 4 * i); }  // HDAT offset of payload word i
    uint64_t groupRecord(uint64_t group) const { return headerWords + group * groupStride; }  // word index
    uint64_t groups() const { return (anchorOffset - headerWords) / groupStride; }
    // HDAT bit offset of the descriptor in `slot` of `group`.
    uint64_t descriptorBit(uint64_t group, uint32_t slot) const {
        return 8 * at + (groupRecord(group) + 1) * 32 + uint64_t(slot) * descBits;
    }
};

// The header of a Rice payload (codec-rice.md "Header") and where its group records are.
struct RicePayload {
    uint64_t at = 0, size = 0;  // in HDAT
    uint32_t info = 0, baseBits = 0, prefixBits = 0, groupLog2 = 0, anchors = 0, quantized = 0;
    uint32_t headerWords = 0, groupStride = 0, rowStride = 0, anchorOffset = 0;

    RicePayload(const Parts& p, uint32_t record) {
        const auto& d = p.q.sections().heightfieldData;
        const Bytes hdat(d.begin(), d.end());
        at = p.hf(record).offset;
        size = p.hf(record + 1).offset - at;
        info = rd32(hdat, size_t(at));
        baseBits = info & 63, prefixBits = info >> 6 & 31, groupLog2 = info >> 11 & 7;
        anchors = info >> 14 & 1, quantized = info >> 15 & 1;
        headerWords = 5 + 2 * quantized;
        anchorOffset = rd32(hdat, size_t(at) + 8);
        rowStride = rd32(hdat, size_t(at) + 12);
        groupStride = rd32(hdat, size_t(at) + 16);
    }
    size_t word(uint64_t i) const { return size_t(at + 4 * i); }  // HDAT offset of payload word i
    uint64_t groupRecord(uint64_t group) const { return headerWords + group * groupStride; }
    uint64_t groups() const { return (anchorOffset - headerWords) / groupStride; }
    uint64_t prefixBit(uint64_t group, uint32_t slot) const {
        return 8 * at + (groupRecord(group) + 1) * 32 + uint64_t(slot) * prefixBits;
    }
};

// Bit field access in a byte buffer, LSB first (codec-block.md "Conventions").
uint64_t getBits(const Bytes& b, uint64_t bit, uint32_t n) {
    uint64_t v = 0;
    for (uint32_t i = 0; i < n; ++i) v |= uint64_t(b.at(size_t((bit + i) / 8)) >> ((bit + i) % 8) & 1u) << i;
    return v;
}
void setBits(Bytes& b, uint64_t bit, uint32_t n, uint64_t v) {
    for (uint32_t i = 0; i < n; ++i) {
        uint8_t& byte = b.at(size_t((bit + i) / 8));
        const uint8_t mask = uint8_t(1u << ((bit + i) % 8));
        byte = uint8_t((v >> i & 1) ? byte | mask : byte & ~mask);
    }
}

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
    // Param of codecs 1 and 3 (§7.2, §7.4; raw16_param covers codec 2).
    {
        const Bytes& constant = find("constant_codec_3x2x4_u8.qs");
        const Parts C(constant);
        const uint32_t c = C.findHf([&](uint32_t i) { return C.hf(i).codec == 1; }, "constant");
        add("constant_param", E::kCorrupt, "a constant (codec 1) record with Param = 1",
            parts(constant, [&](FileModel& m) { hdir(m)[hfAt(c) + 2] = 1; }));
        const uint32_t r32 = T.findHf([&](uint32_t i) { return T.hf(i).codec == 3; }, "raw32");
        add("raw32_param", E::kCorrupt, "a raw32 (codec 3) record with Param = 2",
            parts(tall, [&](FileModel& m) { hdir(m)[hfAt(r32) + 2] = 2; }));
        const uint32_t raw = P.findHf([&](uint32_t i) { return P.hf(i).codec == 2; }, "raw16");
        add("raw16_payload_short", E::kCorrupt, "a raw16 payload 4 bytes shorter than its rectangle needs",
            parts(base, [&](FileModel& m) { removeHdat(m, P.hf(raw + 1).offset - 4, 4); }));
    }
    // Codec 4, the block codec (codec-block.md "Validation"): one defect per vector, in a
    // file whose heightfields are all block payloads.
    {
        const Bytes& blk = find("block8_layered_64x64x32_u16.qs");
        const Parts K(blk);
        // A payload with several groups and anchors, and one with a group of at least two blocks.
        const uint32_t a = K.findHf(
            [&](uint32_t i) {
                const BlockPayload b(K, i);
                return K.hf(i).codec == 4 && b.anchors && b.groups() >= 2 && b.groupLog2 >= 1;
            },
            "block with anchors and two groups");
        const BlockPayload A(K, a);
        auto blockFile = [&](const std::function<void(FileModel&, Bytes&)>& patch) {
            return parts(blk, [&](FileModel& m) { patch(m, m.get(kSectionHfData).bytes); });
        };
        add("block_param_5", E::kCorrupt, "a block record with Param (Block_Log2) = 5: blocks of 32 x 32",
            blockFile([&](FileModel& m, Bytes&) { hdir(m)[hfAt(a) + 2] = 5; }));
        add("block_param_1", E::kCorrupt, "a block record with Param (Block_Log2) = 1: blocks of 2 x 2",
            blockFile([&](FileModel& m, Bytes&) { hdir(m)[hfAt(a) + 2] = 1; }));
        add("block_truncated_payload", E::kCorrupt, "a block payload without its last 4 bytes (half of the guard)",
            blockFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + A.size - 4, 4); }));
        add("block_truncated_residuals", E::kCorrupt,
            "a block payload cut 12 bytes before its end: the last group's residuals reach into the guard",
            blockFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + A.size - 12, 4); }));
        add("block_header_only", E::kCorrupt, "a block payload of 16 bytes, shorter than its 5-word header",
            blockFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + 16, A.size - 16); }));
        add("block_reserved_layout_bit", E::kCorrupt, "Layout_Info bit 18 (reserved) set",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), A.info | 1u << 18); }));
        add("block_width_bits_7", E::kCorrupt, "Width_Bits = 7 (at most 6)",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~(7u << 6)) | 7u << 6); }));
        add("block_base_bits_33", E::kCorrupt, "Base_Bits = 33 (at most 32)",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~63u) | 33u); }));
        add("block_prefix_bits_10", E::kCorrupt, "Prefix_Bits = 10 (at most 9)",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~(15u << 9)) | 10u << 9); }));
        add("block_group_log2_5", E::kCorrupt, "Group_Log2 = 5 (at most 4)",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~(7u << 13)) | 5u << 13); }));
        add("block_anchor_base_bits", E::kCorrupt, "anchors with Base_Bits = 26 in 8 x 8 blocks (at most 25)",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~63u) | 26u); }));
        add("block_height", E::kCorrupt, "the Height word is one more than the domain's rows",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(1), rd32(d, A.word(1)) + 1); }));
        add("block_anchor_offset", E::kCorrupt, "Anchor_Offset one word too far",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(2), rd32(d, A.word(2)) + 1); }));
        add("block_row_stride", E::kCorrupt, "Row_Stride one word too large",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(3), rd32(d, A.word(3)) + 1); }));
        add("block_strides", E::kCorrupt, "Descriptor_Bits in the Strides word one too large",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(4), rd32(d, A.word(4)) + (1u << 16)); }));
        const uint64_t lastGroup = A.groups() - 1;
        add("block_residual_offset_past_payload", E::kCorrupt,
            "the last group's Residual_Offset points past the payload",
            blockFile([&](FileModel&, Bytes& d) { wr32(d, A.word(A.groupRecord(lastGroup)), uint32_t(A.size / 4)); }));
        add("block_residual_offset", E::kCorrupt, "group 1's Residual_Offset is one word early",
            blockFile([&](FileModel&, Bytes& d) {
                wr32(d, A.word(A.groupRecord(1)), rd32(d, A.word(A.groupRecord(1))) - 1);
            }));
        // The widest Width the descriptor can hold, in the last block of the last group: its
        // residuals then run past the payload.
        {
            const Bytes hdat(K.q.sections().heightfieldData.begin(), K.q.sections().heightfieldData.end());
            const uint32_t G = 1u << A.groupLog2, B = 1u << K.hf(a).param;
            const uint32_t blocksX = (heightfieldDomains(K.q)[a].w + B - 1) / B;
            const uint32_t slot = blocksX - 1 - (A.rowStride / A.groupStride - 1) * G;  // the row's last block
            const uint64_t bit = A.descriptorBit(lastGroup, slot);
            const uint64_t widest = (uint64_t(1) << A.widthBits) - 1;
            if (getBits(hdat, bit, A.widthBits) == widest) throw std::runtime_error("block width already widest");
            add("block_descriptor_past_payload", E::kCorrupt,
                "the last block's Width set to " + std::to_string(widest) + ": its residuals run past the payload",
                blockFile([&](FileModel&, Bytes& d) { setBits(d, bit, A.widthBits, widest); }));
            const uint64_t prefixBit = A.descriptorBit(0, 1) + A.widthBits + A.anchors + A.baseBits;
            add("block_prefix", E::kCorrupt, "the Prefix of slot 1 of group 0 is one more than slot 0's Width",
                blockFile([&](FileModel&, Bytes& d) {
                    setBits(d, prefixBit, A.prefixBits, getBits(d, prefixBit, A.prefixBits) + 1);
                }));
        }
        add("block_guard", E::kCorrupt, "the last byte of a block payload's guard is 0x01",
            blockFile([&](FileModel&, Bytes& d) { d[size_t(A.at + A.size - 1)] = 1; }));
        add("block_payload_long", E::kCorrupt, "a block payload 4 bytes longer than its layout (a third guard word)",
            blockFile([&](FileModel& m, Bytes& d) {
                d.insert(d.begin() + ptrdiff_t(A.at + A.size), 4, 0);
                Bytes& h = hdir(m);
                for (size_t r = 16 * (size_t(a) + 1); r < h.size(); r += 16) wr64(h, r + 8, rd64(h, r + 8) + 4);
            }));
        const Bytes& lossy = find("lossy_block_quantized_37x29x24_u8.qs");
        const Parts L(lossy);
        const uint32_t qz = L.findHf(
            [&](uint32_t i) { return L.hf(i).codec == 4 && BlockPayload(L, i).quantized; }, "quantised block");
        const BlockPayload Q(L, qz);
        add("block_step_zero", E::kCorrupt, "a quantised block payload with Step = 0", parts(lossy, [&](FileModel& m) {
                wr32(m.get(kSectionHfData).bytes, Q.word(5), 0);
            }));
    }
    // The MIPS section (mipmaps.md "Validation"; texel values by full validation only).
    {
        const Bytes& mipsFile = find("mips_layered_37x29x24_u8.qs");
        const Parts M(mipsFile);
        const Bytes mw(M.q.sections().mipmaps.begin(), M.q.sections().mipmaps.end());
        auto entry = [](uint32_t r, uint32_t field) { return 4 * (4 + 4 * size_t(r) + field); };  // byte offset
        // A record with one-byte values, at least two levels and an even texel of its finest
        // level whose Min and Max can both move by one (tw: its word's byte offset).
        uint32_t r = 0;
        size_t tw = 0;
        for (; r < M.numHf && !tw; r += tw ? 0 : 1) {
            const uint32_t in = rd32(mw, entry(r, 1));
            if ((in & 0xFF) < 2 || (in >> 16 & 0xFF) != 1) continue;
            const size_t tab = 4 * size_t(rd32(mw, entry(r, 0)));
            for (size_t w = 4 * size_t(rd32(mw, tab)); w < 4 * size_t(rd32(mw, tab + 4)) && !tw; w += 4)
                if ((rd32(mw, w) & 0xFF) != 0 && (rd32(mw, w) >> 8 & 0xFF) != 0xFF) tw = w;
        }
        if (!tw) throw std::runtime_error("no MIPS record to break");
        const uint32_t info = rd32(mw, entry(r, 1)), levels = info & 0xFF;
        const size_t table = 4 * size_t(rd32(mw, entry(r, 0)));
        const size_t level0 = 4 * size_t(rd32(mw, table)), topLevel = 4 * size_t(rd32(mw, table + 4 * (levels - 1)));
        auto mips = [&](const std::function<void(Bytes&)>& patch) {
            return parts(mipsFile, [&](FileModel& m) { patch(m.get(kSectionMipmaps).bytes); });
        };
        add("mips_version", E::kCorrupt, "Mips_Version = 2", mips([](Bytes& b) { wr32(b, 0, 2); }));
        add("mips_record_count", E::kCorrupt, "Record_Count one more than the heightfield records",
            mips([](Bytes& b) { wr32(b, 4, rd32(b, 4) + 1); }));
        add("mips_reserved_header", E::kCorrupt, "reserved header word 3 is 1", mips([](Bytes& b) { wr32(b, 12, 1); }));
        add("mips_reserved_entry", E::kCorrupt, "the reserved word of a directory entry is 1",
            mips([&](Bytes& b) { wr32(b, entry(r, 3), 1); }));
        add("mips_level_count", E::kCorrupt, "an entry's Level_Count one more than its domain's levels",
            mips([&](Bytes& b) { wr32(b, entry(r, 1), info + 1); }));
        add("mips_first_level", E::kCorrupt, "an entry's First_Level one more (Level_Count unchanged)",
            mips([&](Bytes& b) { wr32(b, entry(r, 1), info + (1u << 8)); }));
        add("mips_value_bytes", E::kCorrupt, "an entry's Value_Bytes = 3",
            mips([&](Bytes& b) { wr32(b, entry(r, 1), (info & ~(0xFFu << 16)) | 3u << 16); }));
        add("mips_data_offset", E::kCorrupt, "an entry's Data_Offset one word too far",
            mips([&](Bytes& b) { wr32(b, entry(r, 0), rd32(b, entry(r, 0)) + 1); }));
        add("mips_level_table", E::kCorrupt, "a Level_Table word one word too far",
            mips([&](Bytes& b) { wr32(b, table + 4, rd32(b, table + 4) + 1); }));
        add("mips_level_padding", E::kCorrupt, "the padding after the one-byte texel of the top level is not zero",
            mips([&](Bytes& b) { wr32(b, topLevel, rd32(b, topLevel) | 1u << 16); }));
        add("mips_section_long", E::kCorrupt, "4 bytes after the last level", mips([](Bytes& b) { append32(b, 0); }));
        add("mips_section_short", E::kCorrupt, "the section without its last 4 bytes",
            mips([](Bytes& b) { b.resize(b.size() - 4); }));
        add("mips_size_not_multiple", E::kCorrupt, "2 bytes after the last level",
            mips([](Bytes& b) { b.resize(b.size() + 2, 0); }));
        {
            const Bytes& cm = find("mips_constant_codec_3x2x4_u8.qs");
            const Parts CM(cm);
            const uint32_t c = CM.findHf([&](uint32_t i) { return CM.hf(i).codec == 1; }, "constant");
            add("mips_constant_entry", E::kCorrupt, "the entry of a constant (codec 1) record has Value_Base = 4",
                parts(cm, [&](FileModel& m) { wr32(m.get(kSectionMipmaps).bytes, entry(c, 2), 4); }));
        }
        // Texel values: found by full validation only (invariant-violation).
        const uint32_t t0 = rd32(mw, tw), mn = t0 & 0xFF, mx = t0 >> 8 & 0xFF;
        const std::string texel = "texel " + std::to_string(2 * (tw - level0) / 4) + " of a finest level";
        add("mips_min_above_max", E::kInvariantViolation, texel + " holds Min = Max + 1",
            mips([&](Bytes& b) { wr32(b, tw, (t0 & ~0xFFu) | (mx + 1)); }));
        add("mips_max_too_large", E::kInvariantViolation, texel + " holds a Max one above its footprint's",
            mips([&](Bytes& b) { wr32(b, tw, (t0 & ~0xFF00u) | (mx + 1) << 8); }));
        add("mips_min_too_small", E::kInvariantViolation, texel + " holds a Min one below its footprint's",
            mips([&](Bytes& b) { wr32(b, tw, (t0 & ~0xFFu) | (mn - 1)); }));
        add("mips_value_base", E::kInvariantViolation, "an entry's Value_Base one more: every bound is off by one",
            mips([&](Bytes& b) { wr32(b, entry(r, 2), rd32(b, entry(r, 2)) + 1); }));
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
    // Format 1.1: compressed sections (quadstack-format.md §15.5) and codec 6 (§15.4), one
    // defect per vector.
    {
        const Bytes& compact = find("compact_layered_37x29x24_u8.qs");
        const Bytes& plain6 = find("codec6_layered_37x29x24_u8.qs");
        auto compressed = [&](const std::function<void(Bytes&)>& patch) {
            return parts(compact, [&](FileModel& m) { patch(m.get(kSectionHfData).bytes); });
        };
        add("compressed_method_2", E::kCorrupt, "a compressed HDAT with Compression = 2",
            compressed([](Bytes& b) { wr32(b, 0, 2); }));
        add("compressed_dictionary_2048", E::kCorrupt, "a compressed HDAT with Dictionary_Size 2048 (below 4096)",
            compressed([](Bytes& b) { wr32(b, 4, 2048); }));
        add("compressed_dictionary_not_power", E::kCorrupt, "a compressed HDAT with Dictionary_Size 5000",
            compressed([](Bytes& b) { wr32(b, 4, 5000); }));
        add("compressed_size_zero", E::kCorrupt, "a compressed HDAT with Uncompressed_Size 0",
            compressed([](Bytes& b) { wr64(b, 8, 0); }));
        add("compressed_size_larger", E::kCorrupt, "a compressed HDAT whose Uncompressed_Size is one byte more than its stream's",
            compressed([](Bytes& b) { wr64(b, 8, rd64(b, 8) + 1); }));
        add("compressed_size_smaller", E::kCorrupt, "a compressed HDAT whose Uncompressed_Size is one byte less than its stream's",
            compressed([](Bytes& b) { wr64(b, 8, rd64(b, 8) - 1); }));
        add("compressed_size_huge", E::kLimitExceeded, "a compressed HDAT with Uncompressed_Size 2^62",
            compressed([](Bytes& b) { wr64(b, 8, uint64_t(1) << 62); }));
        add("compressed_size_max", E::kLimitExceeded, "a compressed HDAT with Uncompressed_Size 2^64 - 1",
            compressed([](Bytes& b) { wr64(b, 8, ~uint64_t(0)); }));
        add("compressed_header_short", E::kCorrupt, "a compressed HDAT of 12 bytes (its header is 16)",
            compressed([](Bytes& b) { b.resize(12); }));
        add("compressed_no_end_marker", E::kCorrupt, "a compressed HDAT without the last byte of its stream (the end marker)",
            compressed([](Bytes& b) { b.pop_back(); }));
        add("compressed_trailing_byte", E::kCorrupt, "a compressed HDAT with a byte after the end of its stream",
            compressed([](Bytes& b) { b.push_back(0); }));
        add("compressed_stream_damaged", E::kCorrupt, "a compressed HDAT whose first LZMA2 control byte is 0xFF (invalid)",
            compressed([](Bytes& b) { b[16] = 0xFF; }));
        add("compressed_feat", E::kCorrupt, "a FEAT section with Section_Flags bit 1 (Compressed) set",
            parts(compact, [&](FileModel& m) { m.get(kSectionFeatures).flags |= 1u << 1; }));
        add("compressed_none", E::kCorrupt, "FEAT declares Compressed_Sections (bit 8) and no section is compressed",
            parts(plain6, [&](FileModel& m) { m.get(kSectionFeatures).bytes[1] |= 1; }));
        // The first codec 6 record as the file holds it (a reader transcodes them at load).
        const Bytes dir6 = parseModel(plain6).get(kSectionHfDirectory).bytes;
        uint32_t r6 = 0;
        while (16 * size_t(r6 + 1) < dir6.size() && dir6[16 * size_t(r6)] != 6) ++r6;
        if (16 * size_t(r6 + 1) >= dir6.size()) throw std::runtime_error("no codec 6 record");
        const uint64_t at6 = rd64(dir6, 16 * size_t(r6) + 8), size6 = rd64(dir6, 16 * size_t(r6) + 24) - at6;
        auto codec6 = [&](const std::function<void(FileModel&, Bytes&)>& patch) {
            return parts(plain6, [&](FileModel& m) { patch(m, m.get(kSectionHfData).bytes); });
        };
        add("codec6_feat_missing", E::kCorrupt, "codec 6 records in a file whose FEAT does not declare Codec_6 (bit 9)",
            codec6([](FileModel& m, Bytes&) {
                Bytes& f = m.get(kSectionFeatures).bytes;
                f[1] &= uint8_t(~2u);
                if (std::all_of(f.begin(), f.begin() + 8, [](uint8_t c) { return c == 0; })) f[0] = 1;  // Codec_5 instead
            }));
        add("codec6_param_1", E::kCorrupt, "a codec 6 record with Param = 1",
            codec6([&](FileModel& m, Bytes&) { hdir(m)[hfAt(r6) + 2] = 1; }));
        add("codec6_width", E::kCorrupt, "a codec 6 payload whose Width is its owner's plus one",
            codec6([&](FileModel&, Bytes& d) { wr32(d, size_t(at6), rd32(d, size_t(at6)) + 1); }));
        add("codec6_height_zero", E::kCorrupt, "a codec 6 payload with Height 0",
            codec6([&](FileModel&, Bytes& d) { wr32(d, size_t(at6) + 4, 0); }));
        add("codec6_range_zero", E::kCorrupt, "a codec 6 payload with Range 0 over heights that differ",
            codec6([&](FileModel&, Bytes& d) { wr32(d, size_t(at6) + 8, 0); }));
        add("codec6_base_overflow", E::kCorrupt, "a codec 6 record whose Base + Range exceeds 2^32 - 1",
            codec6([&](FileModel& m, Bytes& d) {
                wr32(hdir(m), hfAt(r6) + 4, 0xFFFFFFFFu - rd32(d, size_t(at6) + 8) + 1);  // Base + Range = 2^32
            }));
        add("codec6_truncated", E::kCorrupt, "a codec 6 payload without its last 4 bytes",
            codec6([&](FileModel& m, Bytes&) { removeHdat(m, at6 + size6 - 4, 4); }));
        add("codec6_run_past_end", E::kCorrupt, "a codec 6 payload of one zero run of Width x Height + 1 samples",
            codec6([&](FileModel& m, Bytes& d) {
                const uint64_t n = uint64_t(rd32(d, size_t(at6))) * rd32(d, size_t(at6) + 4);
                Bytes codes = {254};
                for (uint64_t v = n - 1;; v >>= 7) {
                    codes.push_back(uint8_t(v & 127) | (v >= 128 ? 128 : 0));
                    if (v < 128) break;
                }
                codes.resize((codes.size() + 3) / 4 * 4, 0);
                std::copy(codes.begin(), codes.end(), d.begin() + ptrdiff_t(at6 + 12));
                removeHdat(m, at6 + 12 + codes.size(), size6 - 12 - codes.size());
            }));
        add("codec6_escape_small", E::kCorrupt, "a codec 6 payload whose first code is 255 followed by the value 3",
            codec6([&](FileModel& m, Bytes& d) {
                Bytes esc(12, 0);
                esc[0] = 255, esc[1] = 3;  // 255, then z = 3 as a u64 (below 255: not canonical); 3 bytes to keep 4-alignment
                d.insert(d.begin() + ptrdiff_t(at6 + 12), esc.begin(), esc.end());
                Bytes& h = hdir(m);
                for (size_t r = 0; r < h.size(); r += 16)
                    if (rd64(h, r + 8) > at6) wr64(h, r + 8, rd64(h, r + 8) + esc.size());
            }));
    }
    // Format 1.1: brick intervals (quadstack-format.md §15.3, codec-brick.md), one defect per
    // vector, in the file with every kind of block.
    {
        const Bytes& bricks = find("bricks_kinds_45x27x20_u8.qs");
        const QuadStack q = orThrow(readMemory(bricks), "brick vector");
        if (q.brickCount() < 2) throw std::runtime_error("the brick vector has fewer than two bricks");
        uint32_t brickInterval = UINT32_MAX;
        for (uint32_t i = 0; i < q.intervalCount(); ++i)
            if (layout::isBrickAttr(q.sections().intervals[i].attr)) brickInterval = i;
        const layout::BrickRecord b0 = q.sections().bricks[0];
        {
            // Every kind of block: constant (inline and not), min delta, gradient, Haar.
            const std::vector<layout::Rect> rects = q.nodeRects();
            bool seen[5] = {};
            for (uint64_t n = 0; n < q.nodeCount(); ++n)
                for (uint32_t i = q.sections().nodes[n].firstInterval; i < q.sections().nodes[n + 1].firstInterval; ++i) {
                    const uint32_t attr = q.sections().intervals[i].attr;
                    if (!layout::isBrickAttr(attr)) continue;
                    const layout::BrickRecord& r = q.sections().bricks[attr - layout::kBrickAttr];
                    const detail::brick::BrickDims bd{rects[n].w, rects[n].h, r.depth};
                    const uint8_t* headers = q.sections().brickData.data() + r.offset + detail::brick::kHeaderBytes;
                    for (uint64_t k = 0; k < bd.blocks(); ++k) {
                        const uint8_t h = headers[k];
                        seen[h == 0x3F ? 4 : h >> 6] = true;
                    }
                }
            for (int k = 0; k < 5; ++k)
                if (!seen[k]) throw std::runtime_error("the brick vector lacks block kind " + std::to_string(k));
        }
        add("brick_index_outside", E::kCorrupt, "a brick interval whose Brick_Index is the number of bricks",
            parts(bricks, [&](FileModel& m) {
                wr32(m.get(kSectionGstacks).bytes, 8 * size_t(brickInterval), layout::kBrickAttr + uint32_t(q.brickCount()));
            }));
        add("brick_payload_short", E::kCorrupt, "brick 0's payload without its last 8 bytes (offsets moved down)",
            parts(bricks, [&](FileModel& m) {
                Bytes& dir = m.get(kSectionBrickDirectory).bytes;
                Bytes& data = m.get(kSectionBrickData).bytes;
                const uint64_t end = rd64(dir, 16 + 8);
                data.erase(data.begin() + ptrdiff_t(end - 8), data.begin() + ptrdiff_t(end));
                for (size_t r = 1; r < dir.size() / 16; ++r) wr64(dir, 16 * r + 8, rd64(dir, 16 * r + 8) - 8);
            }));
        add("brick_header_byte", E::kCorrupt, "brick 0's first block header is 0x40 (min delta with k = 0)",
            parts(bricks, [&](FileModel& m) { m.get(kSectionBrickData).bytes[size_t(b0.offset) + 16] = 0x40; }));
        add("brick_z_range", E::kCorrupt, "brick 0's Z0 + Depth is d + 1",
            parts(bricks, [&](FileModel& m) {
                wr32(m.get(kSectionBrickDirectory).bytes, 0, q.dims().d + 1 - b0.depth);
            }));
        add("brick_feat_missing", E::kCorrupt, "a file with BDIR and BDAT whose FEAT section was removed",
            parts(bricks, [&](FileModel& m) {
                std::erase_if(m.sections, [](const Section& x) { return x.id == kSectionFeatures; });
            }));
    }
    // The payload layouts (codec-brick.md "Checks"), one defect per vector.
    {
        namespace bk = detail::brick;
        const Bytes& packed = find("bricks_packed_29x23x17_u8.qs");
        const uint64_t p0 = orThrow(readMemory(packed), "packed vector")
                                .sections()
                                .bricks[brickInLayout(packed, bk::PayloadLayout::kPacked)]
                                .offset;
        auto packedByte = [&](size_t at, uint8_t value) {
            return parts(packed, [&, at, value](FileModel& m) { m.get(kSectionBrickData).bytes[size_t(p0) + at] = value; });
        };
        add("brick_layout_unknown", E::kCorrupt, "a packed brick whose Layout byte is 4", packedByte(9, 4));
        add("brick_packed_bits", E::kCorrupt, "a packed u8 brick with Bits = 9", packedByte(10, 9));
        add("brick_packed_bits_short", E::kCorrupt, "a packed u8 brick with Bits = 7: its values end 1/8 early",
            packedByte(10, 7));
        add("brick_packed_offset_bytes", E::kCorrupt, "a packed brick with Offset_Bytes = 4", packedByte(8, 4));

        const Bytes& dict = find("bricks_dictionary_37x29x19_u16.qs");
        const QuadStack q = orThrow(readMemory(dict), "dictionary vector");
        const uint64_t d0 = q.sections().bricks[brickInLayout(dict, bk::PayloadLayout::kDictionary)].offset;
        const uint8_t* payload = q.sections().brickData.data() + d0;
        uint32_t entries = 0;
        std::memcpy(&entries, payload + 12, 4);
        if (entries < 2 || payload[10] == 0) throw std::runtime_error("the dictionary vector's brick has one entry");
        uint64_t blocks = 0;
        std::memcpy(&blocks, payload, 8);
        const uint64_t entryOffsets = (16 + (blocks * payload[10] + 7) / 8 + 7) / 8 * 8;  // E of codec-brick.md
        auto dictFile = [&](const std::function<void(uint8_t*)>& patch) {
            return parts(dict, [&](FileModel& m) { patch(m.get(kSectionBrickData).bytes.data() + d0); });
        };
        add("brick_dictionary_first_use", E::kCorrupt, "a dictionary brick whose block 0 names entry 1 (not in order of first use)",
            dictFile([](uint8_t* p) { p[16] |= 1; }));
        add("brick_dictionary_no_entries", E::kCorrupt, "a dictionary brick with Num_Entries = 0",
            dictFile([](uint8_t* p) { std::memset(p + 12, 0, 4); }));
        add("brick_dictionary_index_bits", E::kCorrupt, "a dictionary brick whose Index_Bits is one more than it needs",
            dictFile([](uint8_t* p) { ++p[10]; }));
        add("brick_dictionary_entry_offset", E::kCorrupt, "a dictionary brick whose Entry_Offsets[1] is one more",
            dictFile([&](uint8_t* p) { ++p[entryOffsets + payload[8]]; }));

        const Bytes& runs = find("bricks_column_runs_31x27x40_u16.qs");
        const QuadStack qr = orThrow(readMemory(runs), "column-runs vector");
        const uint32_t rb = brickInLayout(runs, bk::PayloadLayout::kColumnRuns);
        const uint64_t r0 = qr.sections().bricks[rb].offset;
        const uint8_t* rp = qr.sections().brickData.data() + r0;
        const uint32_t valueBits = rp[10], topBits = rp[11], countBits = rp[12];
        layout::Rect rrect{};  // the rectangle of the node whose interval holds brick rb
        const std::vector<layout::Rect> rects = qr.nodeRects();
        for (uint64_t nd = 0; nd < qr.nodeCount(); ++nd)
            for (uint32_t i = qr.sections().nodes[nd].firstInterval; i < qr.sections().nodes[nd + 1].firstInterval; ++i)
                if (qr.sections().intervals[i].attr == layout::kBrickAttr + rb) rrect = rects[nd];
        const bk::RunsLayout rl = bk::runsLayoutFor({rrect.w, rrect.h, qr.sections().bricks[rb].depth}, valueBits, countBits, 0);
        if (rl.countBits == 0 || valueBits == 0) throw std::runtime_error("the column-runs vector's brick has no fields");
        auto runsFile = [&](const std::function<void(uint8_t*)>& patch) {
            return parts(runs, [&](FileModel& m) { patch(m.get(kSectionBrickData).bytes.data() + r0); });
        };
        add("brick_runs_top_bits", E::kCorrupt, "a column-runs brick whose Top_Bits is one more than the depth needs",
            runsFile([](uint8_t* p) { ++p[11]; }));
        add("brick_runs_count_bits", E::kCorrupt, "a column-runs brick with Count_Bits = 0",
            runsFile([](uint8_t* p) { p[12] = 0; }));
        add("brick_runs_group_offset", E::kCorrupt, "a column-runs brick whose Group_Offsets[1] is one more",
            runsFile([&](uint8_t* p) { ++p[rl.groupOffsets + rp[8]]; }));
        add("brick_runs_same_value", E::kCorrupt, "a column-runs brick whose column 0 has two adjacent runs of one value",
            runsFile([&](uint8_t* p) {
                // Run 1's value field (Value_Bits bits at bit Value_Bits + Top_Bits) set to run 0's.
                const uint64_t data = (rl.groupOffsets + (rl.groups + 1) * rp[8] + 7) / 8 * 8;
                for (uint32_t i = 0; i < valueBits; ++i) {
                    const uint64_t from = i, to = valueBits + topBits + i;
                    const uint32_t bit = (p[data + from / 8] >> (from % 8)) & 1;
                    uint8_t& byte = p[data + to / 8];
                    byte = uint8_t(bit ? byte | (1u << (to % 8)) : byte & ~(1u << (to % 8)));
                }
            }));
    }
    // Format 1.1: the FEAT gate (quadstack-format.md §15.1) and codec 5 (codec-rice.md
    // "Validation"), one defect per vector, in files whose heightfields are Rice payloads.
    {
        const Bytes& rice = find("rice8_layered_64x64x32_u16.qs");
        const Parts R(rice);
        auto featFile = [&](const std::function<void(Bytes&)>& patch) {
            return parts(rice, [&](FileModel& m) { patch(m.get(kSectionFeatures).bytes); });
        };
        add("feat_missing", E::kCorrupt, "a file with codec 5 records whose FEAT section was removed",
            parts(rice, [&](FileModel& m) {
                std::erase_if(m.sections, [](const Section& x) { return x.id == kSectionFeatures; });
            }));
        add("feat_unknown_bit", E::kUnsupportedVersion, "FEAT Feature_Bits with bit 7 (unknown in 1.1) set",
            featFile([](Bytes& f) { f[0] |= 0x80; }));
        add("feat_bit_63", E::kUnsupportedVersion, "FEAT Feature_Bits with bit 63 set",
            featFile([](Bytes& f) { f[7] |= 0x80; }));
        add("feat_zero_bits", E::kCorrupt, "FEAT Feature_Bits = 0",
            featFile([](Bytes& f) { std::fill(f.begin(), f.begin() + 8, 0); }));
        add("feat_reserved_byte", E::kCorrupt, "FEAT reserved byte 8 is 1", featFile([](Bytes& f) { f[8] = 1; }));
        add("feat_size_72", E::kCorrupt, "a FEAT section of 72 bytes", featFile([](Bytes& f) { f.resize(72, 0); }));
        add("feat_not_required", E::kCorrupt, "a FEAT section without the Required flag",
            parts(rice, [&](FileModel& m) { m.get(kSectionFeatures).flags = 0; }));
        add("feat_in_minor_0", E::kCorrupt, "a FEAT section in a file of Version_Minor 0",
            header(rice, [](Bytes& b) { wr16(b, kOffVersionMinor, 0); }));

        const uint32_t a = R.findHf(
            [&](uint32_t i) {
                if (R.hf(i).codec != 5) return false;
                const RicePayload b(R, i);
                return b.anchors && b.groups() >= 2 && b.groupLog2 >= 1;
            },
            "rice payload with anchors and two groups of two blocks");
        const RicePayload A(R, a);
        auto riceFile = [&](const std::function<void(FileModel&, Bytes&)>& patch) {
            return parts(rice, [&](FileModel& m) { patch(m, m.get(kSectionHfData).bytes); });
        };
        add("rice_param_5", E::kCorrupt, "a codec 5 record with Param (Block_Log2) = 5",
            riceFile([&](FileModel& m, Bytes&) { hdir(m)[hfAt(a) + 2] = 5; }));
        add("rice_truncated_payload", E::kCorrupt, "a codec 5 payload without its last 4 bytes (half of the guard)",
            riceFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + A.size - 4, 4); }));
        add("rice_truncated_data", E::kCorrupt, "a codec 5 payload cut 12 bytes before its end",
            riceFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + A.size - 12, 4); }));
        add("rice_header_only", E::kCorrupt, "a codec 5 payload of 16 bytes, shorter than its header",
            riceFile([&](FileModel& m, Bytes&) { removeHdat(m, A.at + 16, A.size - 16); }));
        add("rice_reserved_layout_bit", E::kCorrupt, "codec 5 Layout_Info bit 16 (reserved) set",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), A.info | 1u << 16); }));
        add("rice_base_bits_33", E::kCorrupt, "codec 5 Base_Bits = 33",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~63u) | 33u); }));
        add("rice_prefix_bits_25", E::kCorrupt, "codec 5 Prefix_Bits = 25 (at most 24)",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~(31u << 6)) | 25u << 6); }));
        add("rice_group_log2_5", E::kCorrupt, "codec 5 Group_Log2 = 5 (at most 4)",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~(7u << 11)) | 5u << 11); }));
        add("rice_anchor_base_bits", E::kCorrupt, "codec 5 anchors with Base_Bits = 26 in 8 x 8 blocks",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(0), (A.info & ~63u) | 26u); }));
        add("rice_height", E::kCorrupt, "codec 5 Height one more than the domain's rows",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(1), rd32(d, A.word(1)) + 1); }));
        add("rice_anchor_offset", E::kCorrupt, "codec 5 Anchor_Offset one word too far",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(2), rd32(d, A.word(2)) + 1); }));
        add("rice_row_stride", E::kCorrupt, "codec 5 Row_Stride one word too large",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(3), rd32(d, A.word(3)) + 1); }));
        add("rice_group_stride", E::kCorrupt, "codec 5 Group_Stride one word too large",
            riceFile([&](FileModel&, Bytes& d) { wr32(d, A.word(4), rd32(d, A.word(4)) + 1); }));
        add("rice_data_offset", E::kCorrupt, "codec 5: group 1's Data_Offset one word too far",
            riceFile([&](FileModel&, Bytes& d) {
                const size_t w = A.word(A.groupRecord(1));
                wr32(d, w, rd32(d, w) + 1);
            }));
        add("rice_prefix", E::kCorrupt, "codec 5: the Prefix of slot 1 of group 0 one bit too large",
            riceFile([&](FileModel&, Bytes& d) {
                const uint64_t b = A.prefixBit(0, 1);
                setBits(d, b, A.prefixBits, getBits(d, b, A.prefixBits) + 1);
            }));
        // The first block's head: Mode (1 bit with anchors), then K (6 bits).
        const uint64_t head = 8 * A.at + uint64_t(rd32(Bytes(R.q.sections().heightfieldData.begin(),
                                                              R.q.sections().heightfieldData.end()),
                                                        A.word(A.groupRecord(0)))) *
                                             32;
        add("rice_k_34", E::kCorrupt, "codec 5: the first block's K is 34 (at most 33)",
            riceFile([&](FileModel&, Bytes& d) { setBits(d, head + A.anchors, 6, 34); }));
        add("rice_guard", E::kCorrupt, "codec 5: the last guard byte is 1",
            riceFile([&](FileModel&, Bytes& d) { d[size_t(A.at + A.size - 1)] = 1; }));
    }
    // Format 1.1, feature Variables (§15.2): the VARS section and Tree_Index, one defect
    // per vector, in the two-variable file. The dimensions of a variable cannot differ
    // from the header's (they are not stored per variable), so there is no vector for it.
    {
        const Bytes& two = find("variables_strat_lithok_24x20x16_u16_u8.qs");
        auto at = [](FileModel& m, uint32_t id, uint32_t tree) -> Section& {
            for (Section& s : m.sections)
                if (s.id == id && (s.flags & kTreeIndexMask) >> kTreeIndexShift == tree) return s;
            throw std::runtime_error("no section " + sectionName(id) + " of tree " + std::to_string(tree));
        };
        auto setTree = [](Section& s, uint32_t tree) {
            s.flags = (s.flags & ~kTreeIndexMask) | tree << kTreeIndexShift;
        };
        // VARS entries as the spec lays them out, to rewrite the section field by field.
        struct VarEntry {
            uint8_t tree, type, flags, reserved;
            uint32_t nodata;
            double scale, offset;
            std::string name, units;
        };
        auto readVars = [](const Bytes& b) {
            std::vector<VarEntry> out;
            size_t p = 4;
            auto text = [&] {
                const uint32_t n = rd32(b, p);
                std::string t(b.begin() + ptrdiff_t(p + 4), b.begin() + ptrdiff_t(p + 4 + n));
                p += 4 + n;
                return t;
            };
            for (uint32_t k = 0; k < rd32(b, 0); ++k) {
                VarEntry e{b[p], b[p + 1], b[p + 2], b[p + 3], rd32(b, p + 4), 0, 0, {}, {}};
                uint64_t sb = rd64(b, p + 8), ob = rd64(b, p + 16);
                std::memcpy(&e.scale, &sb, 8);
                std::memcpy(&e.offset, &ob, 8);
                p += 24;
                e.name = text();
                e.units = text();
                out.push_back(e);
            }
            return out;
        };
        auto writeVars = [](const std::vector<VarEntry>& vars) {
            Bytes b;
            append32(b, uint32_t(vars.size()));
            for (const VarEntry& e : vars) {
                b.insert(b.end(), {e.tree, e.type, e.flags, e.reserved});
                append32(b, e.nodata);
                uint64_t sb, ob;
                std::memcpy(&sb, &e.scale, 8);
                std::memcpy(&ob, &e.offset, 8);
                b.resize(b.size() + 16);
                wr64(b, b.size() - 16, sb);
                wr64(b, b.size() - 8, ob);
                for (const std::string* t : {&e.name, &e.units}) {
                    append32(b, uint32_t(t->size()));
                    b.insert(b.end(), t->begin(), t->end());
                }
            }
            return b;
        };
        auto varsFile = [&](const std::function<void(std::vector<VarEntry>&)>& patch) {
            return parts(two, [&](FileModel& m) {
                Bytes& b = m.get(kSectionVariables).bytes;
                auto vars = readVars(b);
                patch(vars);
                b = writeVars(vars);
            });
        };
        add("vars_duplicate_tree_section", E::kCorrupt,
            "the second variable's GSTK has Tree_Index 0: (Section_Id, Tree_Index) = (GSTK, 0) twice",
            parts(two, [&](FileModel& m) { setTree(at(m, kSectionGstacks, 1), 0); }));
        add("vars_missing_tree_section", E::kCorrupt, "the HDAT section of the second variable (Tree_Index 1) removed",
            parts(two, [&](FileModel& m) {
                const Section* h = &at(m, kSectionHfData, 1);
                m.sections.erase(m.sections.begin() + (h - m.sections.data()));
            }));
        add("vars_tree_index_no_variable", E::kCorrupt, "the MIPS section of Tree_Index 1 moved to Tree_Index 2, which no variable names",
            parts(two, [&](FileModel& m) { setTree(at(m, kSectionMipmaps, 1), 2); }));
        add("vars_shared_section_tree_index", E::kCorrupt, "the shared GEOR section with Tree_Index 1",
            parts(two, [&](FileModel& m) { setTree(m.get(kSectionGeoref), 1); }));
        add("vars_without_feature_bit", E::kCorrupt,
            "a VARS section (one variable, as the header) in a file whose FEAT declares Codec_5 only",
            parts(find("rice8_layered_64x64x32_u16.qs"), [&](FileModel& m) {
                std::vector<VarEntry> one{{0, 2, 0, 0, 0, 1.0, 0.0, "only", ""}};
                const auto feat = std::find_if(m.sections.begin(), m.sections.end(),
                                               [](const Section& s) { return s.id == kSectionFeatures; });
                m.sections.insert(feat + 1, Section{kSectionVariables, kSectionFlagRequired, writeVars(one)});
            }));
        add("vars_feature_without_section", E::kCorrupt, "FEAT declares Variables, the VARS section removed",
            parts(two, [&](FileModel& m) {
                const Section* v = &m.get(kSectionVariables);
                m.sections.erase(m.sections.begin() + (v - m.sections.data()));
            }));
        add("vars_name_empty", E::kCorrupt, "VARS: the second variable's Name has length 0",
            varsFile([](std::vector<VarEntry>& v) { v[1].name.clear(); }));
        add("vars_name_256_bytes", E::kCorrupt, "VARS: the second variable's Name is 256 bytes (at most 255)",
            varsFile([](std::vector<VarEntry>& v) { v[1].name.assign(256, 'n'); }));
        add("vars_name_past_end", E::kCorrupt, "VARS: the last Units length runs past the end of the section",
            parts(two, [&](FileModel& m) {
                Bytes& b = m.get(kSectionVariables).bytes;
                wr32(b, b.size() - 4 - readVars(b).back().units.size(), 1000);
            }));
        add("vars_name_twice", E::kCorrupt, "VARS: both variables are named 'strat'",
            varsFile([](std::vector<VarEntry>& v) { v[1].name = v[0].name; }));
        add("vars_count_zero", E::kCorrupt, "VARS: Variable_Count = 0",
            parts(two, [&](FileModel& m) { m.get(kSectionVariables).bytes = Bytes(4, 0); }));
        add("vars_entry_tree_index", E::kCorrupt, "VARS: the second variable's Tree_Index is 0 (expected 1)",
            varsFile([](std::vector<VarEntry>& v) { v[1].tree = 0; }));
        add("vars_type_differs_from_header", E::kCorrupt,
            "VARS: variable 0's Attribute_Type is 4, the header's 2",
            varsFile([](std::vector<VarEntry>& v) { v[0].type = 4; }));
        add("vars_scale_zero", E::kCorrupt, "VARS: the second variable's Scale_Factor is 0",
            varsFile([](std::vector<VarEntry>& v) { v[1].scale = 0; }));
        add("vars_lithok_structure", E::kCorrupt,
            "the second variable's tree: node 0's First_Interval is 1 (S3), reported for that variable",
            parts(two, [&](FileModel& m) { wr32(at(m, kSectionTree, 1).bytes, 4, 1); }));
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
    if (v.variables.empty()) return;
    Dataset ds = orThrow(readDatasetMemory(v.bytes, ro), v.name);
    if (ds.variables.size() != v.variables.size()) throw std::runtime_error(v.name + ": variable count");
    for (size_t k = 0; k < v.variables.size(); ++k) {
        const Volume got = orThrow(ds.variables[k].data.decode(1), v.name + " decode");
        if (ds.variables[k].name != v.variables[k].first ||
            firstDifference(v.variables[k].second.view(), got.view()))
            throw std::runtime_error(v.name + ": variable " + std::to_string(k) + " differs");
    }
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
    const auto valid = validVectors(dir);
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

    std::ostringstream varManifest;
    varManifest << "# Valid QuadStack test vectors of several variables (format-spec/vectors/README.md): every\n"
                   "# variable's decoded volume. MANIFEST gives variable 0's.\n"
                   "# file variable-index name type sha256-of-decoded-volume\n";
    for (const Valid& v : valid)
        for (size_t k = 0; k < v.variables.size(); ++k) {
            const Volume& vol = v.variables[k].second;
            varManifest << v.name << ' ' << k << ' ' << v.variables[k].first << ' ' << attrTypeName(vol.type()) << ' '
                        << sha256Hex(vol.data(), vol.byteSize()) << '\n';
        }
    const std::string vm = varManifest.str();
    writeBytes(dir / "VARIABLES", Bytes(vm.begin(), vm.end()));

    std::ostringstream sampledManifest;
    sampledManifest << "# Valid QuadStack test vectors too large to decode whole (format-spec/vectors/README.md).\n"
                       "# file width height depth type samples(x,y,z=value/x,y,z=value/...) description\n";
    const auto sampled = sampledVectors(dir);
    for (const Sampled& v : sampled) {
        checkSampled(v);
        writeBytes(dir / v.name, v.bytes);
        sampledManifest << v.name << ' ' << v.dims.w << ' ' << v.dims.h << ' ' << v.dims.d << ' '
                        << attrTypeName(v.type) << ' ';
        for (size_t i = 0; i < v.samples.size(); ++i) {
            const Sample& p = v.samples[i];
            sampledManifest << (i ? "/" : "") << p.x << ',' << p.y << ',' << p.z << '=' << p.value;
        }
        sampledManifest << ' ' << v.description << '\n';
    }
    const std::string sm = sampledManifest.str();
    writeBytes(dir / "SAMPLES", Bytes(sm.begin(), sm.end()));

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
    std::cout << "wrote " << valid.size() << " valid, " << sampled.size() << " sampled and " << invalid.size()
              << " invalid vectors with their manifests to "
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
