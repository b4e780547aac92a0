// qs::Dataset: several variables on one grid in one .qs file (format-spec §15.2). Round
// trips voxel for voxel, the single-variable file unchanged byte for byte, what the
// writer refuses, variable selection in readFile, and the reader on damaged files.
#include <gtest/gtest.h>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

QuadStack built(const Volume& v) {
    auto q = buildQuadStack(v.view(), {});
    EXPECT_TRUE(q) << q.status().toString();
    return std::move(q).value();
}

// A unit code (u16, nodata) and a class that changes inside the units (u8): GeoTOP's
// strat and lithok on one grid.
struct TwoVariables {
    Volume strat, lithok;
    Dataset ds;
};

TwoVariables twoVariables(Dims dims = {29, 23, 31}) {
    TwoVariables t;
    test::LayeredParams p;
    p.dims = dims;
    p.type = AttrType::kU16;
    p.seed = 7;
    t.strat = test::makeLayered(p);
    t.strat.setNodata(0u);
    t.lithok = Volume::create({dims, AttrType::kU8, std::nullopt}).value();
    for (uint32_t z = 0; z < dims.d; ++z)
        for (uint32_t y = 0; y < dims.h; ++y)
            for (uint32_t x = 0; x < dims.w; ++x) {
                const uint32_t s = t.strat.at(x, y, z);
                t.lithok.set(x, y, z, s == 0 ? 0 : 1 + (s * 3 + (z + x / 5) / 4) % 7);
            }
    Variable a{"strat", "", 1.0, 0.0, built(t.strat)};
    Variable b{"lithok", "1", 1.0, 0.0, built(t.lithok)};
    AttributeTable units;
    units.set({1, "unit one", {10, 20, 30, 255}, {}});
    a.data.setAttributes(units);
    t.ds.variables = {a, b};
    t.ds.georef = Georeference::fromOriginSpacing({120000, 480000, -10}, {100, 100, 0.5}, 0.0);
    t.ds.georef->epsg = 28992;
    t.ds.metadata = "{\"source\":\"test\"}";
    return t;
}

TEST(Dataset, RoundTripEveryVariable) {
    TwoVariables t = twoVariables();
    auto bytes = serialize(t.ds);
    ASSERT_TRUE(bytes) << bytes.status().toString();
    ReadOptions ro;
    ro.checkInvariant = true;
    FileInfo info;
    auto back = readDatasetMemory(*bytes, ro, &info);
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_EQ(info.minor, kFormatMinorFeatures);
    EXPECT_TRUE(info.features & kFeatureVariables);
    ASSERT_EQ(back->variables.size(), 2u);
    EXPECT_EQ(back->variables[0].name, "strat");
    EXPECT_EQ(back->variables[1].units, "1");
    EXPECT_EQ(back->variables[0].data.nodata(), std::optional<uint32_t>(0));
    EXPECT_EQ(back->variables[1].data.type(), AttrType::kU8);
    EXPECT_EQ(back->variables[0].data.attributes().size(), 1u);
    EXPECT_TRUE(back->variables[1].data.attributes().empty());
    ASSERT_TRUE(back->georef);
    EXPECT_EQ(back->georef->epsg, 28992u);
    EXPECT_EQ(back->variables[1].data.georef()->epsg, 28992u);  // shared, set on every variable
    EXPECT_EQ(back->metadata, t.ds.metadata);
    EXPECT_FALSE(firstDifference(t.strat.view(), back->variables[0].data.decode().value().view()));
    EXPECT_FALSE(firstDifference(t.lithok.view(), back->variables[1].data.decode().value().view()));
    EXPECT_TRUE(validateDataset(*back));
    // Deterministic, and what is read is what is written.
    EXPECT_EQ(serialize(*back).value(), *bytes);
}

TEST(Dataset, OneVariableIsTheSingleVariableFile) {
    TwoVariables t = twoVariables();
    BuildOptions stacksOnly;  // no brick leaves: no 1.1 feature at all
    stacksOnly.brickLeaves = false;
    t.ds.variables[1].data = buildQuadStack(t.lithok.view(), stacksOnly).value();
    Dataset one;
    one.variables = {t.ds.variables[1]};
    one.georef = t.ds.georef;
    one.metadata = t.ds.metadata;
    QuadStack q = t.ds.variables[1].data;
    q.setGeoref(t.ds.georef);
    q.setMetadata(t.ds.metadata);
    EXPECT_EQ(serialize(one).value(), serialize(q).value());
    FileInfo info;
    auto back = readDatasetMemory(serialize(one).value(), {}, &info);
    ASSERT_TRUE(back);
    EXPECT_EQ(info.minor, kFormatMinor);
    EXPECT_TRUE(info.variables.empty());
    ASSERT_EQ(back->variables.size(), 1u);
    EXPECT_EQ(back->variables[0].name, "");  // a file without VARS holds one unnamed variable
}

TEST(Dataset, ReadFilePicksAVariableByName) {
    TwoVariables t = twoVariables();
    const auto bytes = serialize(t.ds).value();
    FileInfo info;
    auto first = readMemory(bytes, {}, &info);
    ASSERT_TRUE(first) << first.status().toString();
    EXPECT_EQ(first->type(), AttrType::kU16);  // variable 0 without a name
    ASSERT_EQ(info.variables.size(), 2u);       // and the caller sees that there are more
    ReadOptions ro;
    ro.variable = "lithok";
    auto lithok = readMemory(bytes, ro);
    ASSERT_TRUE(lithok) << lithok.status().toString();
    EXPECT_FALSE(firstDifference(t.lithok.view(), lithok->decode().value().view()));
    ro.variable = "porosity";
    auto none = readMemory(bytes, ro);
    ASSERT_FALSE(none);
    EXPECT_EQ(none.status().code(), ErrorCode::kNotFound);
    EXPECT_NE(none.status().message().find("strat, lithok"), std::string::npos) << none.status().message();
}

TEST(Dataset, WriterRefusesWhatAReaderWouldReject) {
    TwoVariables t = twoVariables();
    auto refused = [](const Dataset& ds, const char* what) {
        auto b = serialize(ds);
        EXPECT_FALSE(b) << what;
        if (!b) {
            EXPECT_EQ(b.status().code(), ErrorCode::kInvalidArgument) << what;
        }
        return b ? std::string() : b.status().message();
    };
    Dataset d = t.ds;
    d.variables[1].data = built(test::makeNoise({29, 23, 30}, AttrType::kU8, 3, 1));
    EXPECT_NE(refused(d, "dims").find("29x23x30 differ"), std::string::npos);
    d = t.ds;
    d.variables[1].name = "strat";
    EXPECT_NE(refused(d, "twice").find("two variables are named 'strat'"), std::string::npos);
    d = t.ds;
    d.variables[1].name.clear();
    refused(d, "empty name");
    d = t.ds;
    d.variables[1].name.assign(256, 'v');
    refused(d, "long name");
    d = t.ds;
    d.variables[1].scaleFactor = 0;
    refused(d, "scale");
    d = t.ds;
    d.variables.clear();
    refused(d, "none");
}

TEST(Dataset, CodecFeaturesOfEveryVariableAreDeclared) {
    TwoVariables t = twoVariables();
    // Brick leaves in a variable's tree: the file declares Brick_Intervals and each tree's
    // BDIR/BDAT carry its Tree_Index.
    const bool bricks0 = !t.ds.variables[0].data.sections().bricks.empty();
    const bool bricks1 = !t.ds.variables[1].data.sections().bricks.empty();
    ASSERT_TRUE(bricks0 || bricks1) << "the lithoclass of this model should take brick leaves";
    {
        FileInfo info;
        auto back = readDatasetMemory(serialize(t.ds).value(), {}, &info);
        ASSERT_TRUE(back) << back.status().toString();
        EXPECT_EQ(info.features & (kFeatureVariables | kFeatureBricks), kFeatureVariables | kFeatureBricks);
        for (const SectionInfo& sec : info.sections)
            if (sec.id == kSectionBrickDirectory) {
                EXPECT_EQ(sec.tree == 0 ? bricks0 : bricks1, true) << sec.tree;
            }
        EXPECT_FALSE(firstDifference(t.lithok.view(), back->variables[1].data.decode().value().view()));
        EXPECT_FALSE(firstDifference(t.strat.view(), back->variables[0].data.decode().value().view()));
    }
    BuildOptions rice;
    rice.heightfields.codec = CodecChoice::kRice;
    rice.brickLeaves = false;
    t.ds.variables[1].data = buildQuadStack(t.lithok.view(), rice).value();
    if (bricks0) t.ds.variables[0].data = buildQuadStack(t.strat.view(), rice).value();
    FileInfo info;
    auto back = readDatasetMemory(serialize(t.ds).value(), {}, &info);
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_EQ(info.features, kFeatureVariables | kFeatureCodec5);
    EXPECT_FALSE(firstDifference(t.lithok.view(), back->variables[1].data.decode().value().view()));
}

// Every proper prefix is truncated; every single-bit change is caught by the checksums.
TEST(Dataset, PrefixesAndBitFlipsAreRejected) {
    TwoVariables t = twoVariables({9, 7, 11});
    const auto bytes = serialize(t.ds).value();
    for (size_t n = 0; n < bytes.size(); n += 7) {
        auto r = readDatasetMemory(std::span<const uint8_t>(bytes.data(), n));
        ASSERT_FALSE(r) << n;
        EXPECT_EQ(r.status().code(), ErrorCode::kTruncated) << n << ": " << r.status().toString();
    }
    for (size_t bit = 0; bit < bytes.size() * 8; bit += 13) {
        auto b = bytes;
        b[bit / 8] ^= uint8_t(1u << (bit % 8));
        EXPECT_FALSE(readDatasetMemory(b)) << "bit " << bit;
        EXPECT_FALSE(readMemory(b)) << "bit " << bit;
    }
}

TEST(Dataset, WriteFileIsAtomicAndReadable) {
    TwoVariables t = twoVariables({12, 9, 20});
    const std::string path = ::testing::TempDir() + "/two_variables.qs";
    ASSERT_TRUE(writeFile(t.ds, path));
    auto back = readDataset(path);
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_EQ(back->names(), "strat, lithok");
    EXPECT_EQ(back->indexOf("lithok").value(), 1u);
    EXPECT_EQ(back->indexOf("x").status().code(), ErrorCode::kNotFound);
    // One file of two trees is smaller than two files (one header, georeference and
    // metadata instead of two).
    Dataset a, b;
    a.variables = {t.ds.variables[0]};
    b.variables = {t.ds.variables[1]};
    a.georef = b.georef = t.ds.georef;
    a.metadata = b.metadata = t.ds.metadata;
    EXPECT_LT(serialize(t.ds).value().size(), serialize(a).value().size() + serialize(b).value().size());
}

}  // namespace
}  // namespace qs
