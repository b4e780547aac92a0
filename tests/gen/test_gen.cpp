// Tests of datasets-gen: committed SHA-256 of every family, stats within the ranges
// each family is meant to have, streaming == whole-volume generation whatever the slab
// size and thread count, and bit-exact QuadStack round trips of every family.
#include <gtest/gtest.h>

#include <openssl/evp.h>
#include <png.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "qs/convert/raw.h"
#include "qs/gen/generate.h"
#include "qs/qs.h"

namespace qs::gen {
namespace {

std::string sha256Hex(const uint8_t* data, size_t size) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_MD_CTX* ctx = EVP_MD_CTX_new();
    EXPECT_TRUE(ctx && EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) == 1 && EVP_DigestUpdate(ctx, data, size) == 1 &&
                EVP_DigestFinal_ex(ctx, md, &len) == 1);
    EVP_MD_CTX_free(ctx);
    std::string hex;
    char b[3];
    for (unsigned i = 0; i < len; ++i) {
        std::snprintf(b, sizeof b, "%02x", md[i]);
        hex += b;
    }
    return hex;
}

// A small instance of every family, sized so each test runs in milliseconds.
GenParams small(const std::string& family) {
    GenParams p;
    p.family = family;
    p.scale = family == "strata" ? 0.25 : 0.125;
    return p;
}

Volume mustGenerate(const GenParams& p) {
    auto v = generate(p);
    EXPECT_TRUE(v.hasValue()) << v.status().toString();
    return v.hasValue() ? std::move(v).value() : Volume();
}

// --- The committed hash table --------------------------------------------------------

struct HashEntry {
    GenParams params;
    std::string sha256;
    std::string line;
};

// datasets-gen/sha256.txt: "family scale-or-WxHxD seed type sha256" per line; '#' comments.
std::vector<HashEntry> loadHashTable() {
    std::vector<HashEntry> out;
    std::ifstream f(QS_GEN_SHA_TABLE);
    std::string line;
    while (std::getline(f, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream is(line);
        HashEntry e;
        std::string size, type;
        is >> e.params.family >> size >> e.params.seed >> type >> e.sha256;
        unsigned w, h, d;
        if (std::sscanf(size.c_str(), "%ux%ux%u", &w, &h, &d) == 3)
            e.params.dims = Dims{w, h, d};
        else
            e.params.scale = std::stod(size);
        e.params.type = parseAttrType(type).value();
        e.line = line;
        out.push_back(e);
    }
    return out;
}

class HashTable : public ::testing::TestWithParam<HashEntry> {};

TEST_P(HashTable, BytesMatchCommittedSha256) {
    const HashEntry& e = GetParam();
    for (unsigned threads : {1u, 3u}) {
        GenParams p = e.params;
        p.threads = threads;
        const Volume v = mustGenerate(p);
        const std::string got = sha256Hex(v.data(), v.byteSize());
        EXPECT_EQ(got, e.sha256) << "line '" << e.line << "' with " << threads << " threads gives " << got;
    }
}

INSTANTIATE_TEST_SUITE_P(Gen, HashTable, ::testing::ValuesIn(loadHashTable()),
                         [](const ::testing::TestParamInfo<HashEntry>& i) { return "line" + std::to_string(i.index); });

TEST(HashTableCoverage, EveryFamilyHasAnEntry) {
    std::set<std::string> listed;
    for (const HashEntry& e : loadHashTable()) listed.insert(e.params.family);
    for (const std::string& f : familyNames()) EXPECT_TRUE(listed.count(f)) << f << " has no entry in sha256.txt";
}

// --- Per-family properties -------------------------------------------------------------

class Family : public ::testing::TestWithParam<std::string> {};

// Ranges every family must stay within at its small test scale: layers (values other
// than nodata), mean and max runs per column. They pin what a family is for (a dozen
// units and ~10 runs for the terrains, dozens of runs for the battery, hundreds for
// many-runs, one run for constant) without pinning the exact bytes (the hash does).
struct Expect {
    uint64_t layersMin, layersMax;
    double meanMin, meanMax;
    uint32_t maxMin, maxMax;
};

Expect expectedStats(const std::string& f) {
    if (f == "strata") return {10, 10, 8, 11, 10, 12};
    if (f == "terrain1") return {12, 14, 7, 13, 12, 22};
    if (f == "terrain2") return {10, 12, 6, 13, 12, 24};
    if (f == "battery") return {30, 34, 18, 40, 30, 60};
    if (f == "wing") return {15, 19, 3, 7, 9, 20};
    if (f == "magnetic") return {28, 32, 4, 30, 10, 64};
    if (f == "noise") return {250, 256, 30, 32, 30, 32};
    if (f == "checker") return {2, 2, 32, 32, 32, 32};  // 8-voxel cubes at 1/8 scale: 1 voxel
    if (f == "constant") return {1, 1, 1, 1, 1, 1};
    if (f == "single-layer") return {1, 1, 2, 2, 2, 2};
    if (f == "many-runs") return {12, 12, 150, 350, 200, 450};
    // The -paper variants: at most the paper's Max Layers runs per column (terrain1 14,
    // terrain2 12, battery 34, wing 19, magnetic 32), fewer runs than their families.
    if (f == "terrain1-paper") return {12, 14, 7, 11, 12, 14};
    if (f == "terrain2-paper") return {10, 12, 6, 10, 10, 12};
    if (f == "battery-paper") return {30, 34, 18, 32, 30, 34};
    if (f == "wing-paper") return {15, 19, 1.5, 3, 9, 19};
    if (f == "magnetic-paper") return {28, 32, 3, 30, 10, 32};
    return {};
}

TEST_P(Family, StatsWithinRanges) {
    const auto st = familyStats(small(GetParam()));
    ASSERT_TRUE(st.hasValue()) << st.status().toString();
    const Expect e = expectedStats(GetParam());
    ASSERT_GT(e.layersMax, 0u) << "no expected ranges for " << GetParam();
    EXPECT_GE(st->layers, e.layersMin);
    EXPECT_LE(st->layers, e.layersMax);
    EXPECT_GE(st->meanRunsPerColumn, e.meanMin);
    EXPECT_LE(st->meanRunsPerColumn, e.meanMax);
    EXPECT_GE(st->maxRunsPerColumn, e.maxMin);
    EXPECT_LE(st->maxRunsPerColumn, e.maxMax);
    EXPECT_LE(st->layers, familyInfo(GetParam())->valueCount);
    EXPECT_GE(st->distinctSequences, 1u);
    EXPECT_LE(st->distinctSequences, st->dims.columns());
}

TEST_P(Family, StreamingEqualsWholeVolume) {
    GenParams p = small(GetParam());
    p.threads = 1;
    const Volume whole = mustGenerate(p);
    const Dims d = whole.dims();
    for (uint32_t planes : {1u, 7u, d.d}) {
        for (unsigned threads : {1u, 2u, 5u}) {
            p.threads = threads;
            auto src = makeSource(p);
            ASSERT_TRUE(src.hasValue());
            std::vector<uint8_t> bytes(whole.byteSize());
            const size_t plane = size_t(d.columns()) * attrBytes(p.type);
            for (uint32_t z = 0; z < d.d; z += planes) {
                const uint32_t nz = std::min(planes, d.d - z);
                ASSERT_TRUE((*src)->read(z, nz, bytes.data() + plane * z).isOk());
            }
            EXPECT_EQ(0, std::memcmp(bytes.data(), whole.data(), bytes.size()))
                << planes << " planes per slab, " << threads << " threads";
        }
    }
}

TEST_P(Family, BoxEqualsCropOfWholeVolume) {
    const GenParams p = small(GetParam());
    const Volume whole = mustGenerate(p);
    const Dims d = whole.dims();
    const Box box{d.w / 3, d.h / 4, d.d / 5, d.w - d.w / 5, d.h / 2 + 1, d.d - d.d / 3};
    auto part = generateBox(p, box);
    ASSERT_TRUE(part.hasValue()) << part.status().toString();
    for (uint32_t z = box.z0; z < box.z1; ++z)
        for (uint32_t y = box.y0; y < box.y1; ++y)
            for (uint32_t x = box.x0; x < box.x1; ++x)
                ASSERT_EQ(part->at(x - box.x0, y - box.y0, z - box.z0), whole.at(x, y, z)) << x << " " << y << " " << z;
}

TEST_P(Family, QuadStackRoundTripIsBitExact) {
    const Volume v = mustGenerate(small(GetParam()));
    BuildStats st;
    auto q = buildQuadStack(v.view(), {}, &st);
    ASSERT_TRUE(q.hasValue()) << q.status().toString();
    ASSERT_TRUE(validateStructure(*q).isOk()) << validateStructure(*q).toString();
    ASSERT_TRUE(validateInvariant(*q).isOk()) << validateInvariant(*q).toString();
    auto back = q->decode();
    ASSERT_TRUE(back.hasValue()) << back.status().toString();
    const auto diff = firstDifference(v.view(), back->view());
    EXPECT_FALSE(diff.has_value()) << "first difference at voxel " << *diff;
    EXPECT_EQ(q->desc().nodata, familyInfo(GetParam())->nodata);
}

TEST_P(Family, TypesStoreTheSameValues) {
    GenParams p = small(GetParam());
    const Volume u8 = mustGenerate(p);
    p.type = AttrType::kU16;
    const Volume u16 = mustGenerate(p);
    ASSERT_EQ(u8.dims(), u16.dims());
    const uint64_t n = u8.dims().voxels();
    for (uint64_t i = 0; i < n; ++i) ASSERT_EQ(u8.view().at(i), u16.view().at(i)) << "voxel " << i;
}

TEST_P(Family, SeedChangesExactlyTheSeededFamilies) {
    const bool seeded = GetParam() != "constant" && GetParam() != "checker";
    GenParams p = small(GetParam());
    const Volume a = mustGenerate(p);
    p.seed = 2;
    const Volume b = mustGenerate(p);
    EXPECT_EQ(a == b, !seeded);
}

TEST_P(Family, InfoIsConsistent) {
    const auto info = familyInfo(GetParam());
    ASSERT_TRUE(info.hasValue());
    EXPECT_EQ(info->name, GetParam());
    EXPECT_FALSE(info->description.empty());
    EXPECT_GT(info->valueCount, 0u);
    GenParams p;
    p.family = GetParam();
    EXPECT_EQ(*resolveDims(p), info->dims);
    for (const AttributeInfo& a : info->attributes.entries()) EXPECT_LE(a.value, info->valueCount);
}

INSTANTIATE_TEST_SUITE_P(Gen, Family, ::testing::ValuesIn(familyNames()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                             std::string n = i.param;
                             for (char& c : n)
                                 if (c == '-') c = '_';
                             return n;
                         });

// --- The paper's datasets at scale 1 -------------------------------------------------

// The -paper variants at scale 1 against the paper's Table 1: maximum runs per column (its
// "Max Layers") within 10 %, except the wing, whose model crosses at most 13 runs per
// column (datasets-gen/README.md); mean runs per column as measured (README's table), so
// that a change of the generators shows here.
class PaperStats : public ::testing::TestWithParam<std::string> {};
TEST_P(PaperStats, MatchThePapersMaxLayersAtScale1) {
    struct Want {
        uint32_t paperLayers;
        double mean;
    };
    const std::map<std::string, Want> want = {{"terrain1", {14, 9.09}}, {"terrain2", {12, 8.85}}, {"battery", {34, 28.10}},
                                              {"wing", {19, 2.24}},     {"magnetic", {32, 21.90}}};
    const Want w = want.at(GetParam());
    GenParams p;
    p.family = GetParam() + "-paper";
    const auto st = familyStats(p);
    ASSERT_TRUE(st.hasValue()) << st.status().toString();
    EXPECT_NEAR(st->meanRunsPerColumn, w.mean, 0.005) << p.family;
    EXPECT_LE(st->maxRunsPerColumn, w.paperLayers) << p.family;
    if (GetParam() != "wing") {
        EXPECT_GE(double(st->maxRunsPerColumn), 0.9 * w.paperLayers) << p.family;
    }
    GenParams base;
    base.family = GetParam();
    const auto harder = familyStats(base);
    ASSERT_TRUE(harder.hasValue());
    EXPECT_LT(st->meanRunsPerColumn, harder->meanRunsPerColumn) << "the family stays the harder variant";
}
INSTANTIATE_TEST_SUITE_P(Gen, PaperStats, ::testing::Values("terrain1", "terrain2", "battery", "wing", "magnetic"));

TEST(Gen, PaperResolutions) {
    const std::vector<std::pair<std::string, Dims>> table = {{"terrain1", {1024, 512, 250}}, {"terrain2", {512, 512, 400}},
                                                             {"battery", {512, 512, 210}},   {"wing", {1024, 1024, 163}},
                                                             {"magnetic", {512, 512, 512}},  {"strata", {256, 256, 128}}};
    for (const auto& [name, dims] : table) {
        GenParams p;
        p.family = name;
        EXPECT_EQ(*resolveDims(p), dims) << name;
    }
    GenParams q;
    q.family = "terrain1";
    q.scale = 0.25;
    EXPECT_EQ(*resolveDims(q), (Dims{256, 128, 125}));  // z keeps half: units stay a few voxels thick
    q.family = "magnetic";
    EXPECT_EQ(*resolveDims(q), (Dims{128, 128, 128}));
}

// --- Errors ----------------------------------------------------------------------------

TEST(Gen, BadParametersFailWithCodes) {
    GenParams p;
    p.family = "no-such-family";
    EXPECT_EQ(makeSource(p).status().code(), ErrorCode::kNotFound);
    EXPECT_EQ(familyInfo("x").status().code(), ErrorCode::kNotFound);
    p.family = "strata";
    p.scale = 0;
    EXPECT_EQ(generate(p).status().code(), ErrorCode::kInvalidArgument);
    p.scale = -1;
    EXPECT_EQ(resolveDims(p).status().code(), ErrorCode::kInvalidArgument);
    p.scale = 1;
    p.dims = Dims{4, 0, 4};
    EXPECT_FALSE(makeSource(p).hasValue());
    p.dims = Dims{4, 4, 70000};
    EXPECT_EQ(makeSource(p).status().code(), ErrorCode::kLimitExceeded);
    p.dims = Dims{8, 8, 8};
    auto src = makeSource(p);
    ASSERT_TRUE(src.hasValue());
    std::vector<uint8_t> buf(8 * 8 * 8);
    EXPECT_EQ((*src)->read(4, 5, buf.data()).code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(generateBox(p, Box{0, 0, 0, 9, 1, 1}).status().code(), ErrorCode::kOutOfRange);
}

// --- Stats, preview and the streaming raw writer ----------------------------------------

TEST(Gen, StatsOfAKnownVolume) {
    // Two columns: [1 1 2 2] and [1 1 2 0]; nodata 0.
    Volume v = Volume::create({{2, 1, 4}, AttrType::kU8, 0u}).value();
    const uint32_t a[2][4] = {{1, 1, 2, 2}, {1, 1, 2, 0}};
    for (uint32_t x = 0; x < 2; ++x)
        for (uint32_t z = 0; z < 4; ++z) v.set(x, 0, z, a[x][z]);
    const Sbr sbr = buildSbr(v.view()).value();
    const VolumeStats s = computeStats(sbr, 0u);
    EXPECT_EQ(s.distinctValues, 3u);
    EXPECT_EQ(s.layers, 2u);
    EXPECT_EQ(s.minRunsPerColumn, 2u);
    EXPECT_EQ(s.maxRunsPerColumn, 3u);
    EXPECT_DOUBLE_EQ(s.meanRunsPerColumn, 2.5);
    EXPECT_EQ(s.distinctSequences, 2u);
    EXPECT_EQ(s.sbrRuns, 5u);
    EXPECT_EQ(s.sbrCompactBytes, sbr.compactBytes());
}

TEST(Gen, PreviewIsAPngOfBothSlices) {
    const std::string path = (std::filesystem::temp_directory_path() / "qs_gen_preview_test.png").string();
    GenParams p = small("terrain1");
    ASSERT_TRUE(writePreview(p, path).isOk());
    png_image img;
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    ASSERT_TRUE(png_image_begin_read_from_file(&img, path.c_str())) << img.message;
    const Dims d = *resolveDims(p);
    EXPECT_EQ(img.width, 2 * (d.w + 3) + 6);
    EXPECT_EQ(img.height, std::max(d.d, d.h));
    png_image_free(&img);
    std::filesystem::remove(path);
    EXPECT_FALSE(writePreview(p, "/nonexistent-dir/x.png").isOk());
}

TEST(Gen, StreamingRawWriterWritesTheVolume) {
    const std::string path = (std::filesystem::temp_directory_path() / "qs_gen_stream_test.raw").string();
    const GenParams p = small("battery");
    const Volume whole = mustGenerate(p);
    auto src = makeSource(p);
    ASSERT_TRUE(src.hasValue());
    uint64_t planesSeen = 0;
    // Slabs of ~3 planes, each observed once after it is written.
    const uint64_t plane = whole.dims().columns();
    const Status s = convert::writeRaw(path, **src, 3 * plane, [&](const void*, uint32_t nz) {
        planesSeen += nz;
        return Status::ok();
    });
    ASSERT_TRUE(s.isOk()) << s.toString();
    EXPECT_EQ(planesSeen, whole.dims().d);
    std::ifstream f(path, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    ASSERT_EQ(bytes.size(), whole.byteSize());
    EXPECT_EQ(0, std::memcmp(bytes.data(), whole.data(), bytes.size()));
    // An observer's error aborts the write and leaves no file.
    std::filesystem::remove(path);
    auto src2 = makeSource(p);
    const Status bad = convert::writeRaw(path, **src2, plane, [](const void*, uint32_t) {
        return Status(ErrorCode::kIoError, "stop");
    });
    EXPECT_FALSE(bad.isOk());
    EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace qs::gen
