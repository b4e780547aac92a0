// The golden files of format-spec/vectors: every valid vector loads (mapped and from
// memory), passes full validation and decodes to the manifest's SHA-256; every invalid
// vector is rejected with the manifest's error code, by the load checks or, for
// invariant violations, by full validation only.
#include <gtest/gtest.h>

#include <algorithm>

#include "qs/qs.h"
#include "vectors.h"

namespace qs {
namespace {

using test::InvalidVector;
using test::ValidVector;

class ValidVectorTest : public ::testing::TestWithParam<ValidVector> {};

TEST_P(ValidVectorTest, DecodesToManifestHash) {
    const ValidVector& v = GetParam();
    const std::string path = test::pathOf(v);
    const ReadOptions ro = test::fullValidation();
    FileInfo info;
    auto q = readFile(path, ro, &info);
    ASSERT_TRUE(q) << q.status().toString();
    EXPECT_EQ(q->dims(), (Dims{v.w, v.h, v.d}));
    EXPECT_EQ(attrTypeName(q->type()), v.type);
    EXPECT_TRUE(validateInvariant(*q));
    if (!q->sections().mipmaps.empty()) {
        EXPECT_TRUE(verifyMipmaps(*q));
    }
    auto volume = q->decode();
    ASSERT_TRUE(volume) << volume.status().toString();
    EXPECT_EQ(test::sha256Hex(volume->data(), volume->byteSize()), v.sha256);

    // The same bytes from memory (copied: a std::vector is not kept alive) decode alike.
    const auto bytes = test::readBytes(path);
    auto fromMemory = readMemory(bytes, ro);
    ASSERT_TRUE(fromMemory) << fromMemory.status().toString();
    EXPECT_EQ(fromMemory->decode().value(), *volume);
    EXPECT_EQ(info.fileSize, bytes.size());
}

// The writer is deterministic and writes exactly what a reader reads: a vector holding
// only sections libqs knows, at version 1.0, is re-serialised to the same bytes.
TEST_P(ValidVectorTest, ReserialisesToSameBytes) {
    const ValidVector& v = GetParam();
    const auto bytes = test::readBytes(test::pathOf(v));
    FileInfo info;
    auto q = readMemory(bytes, {}, &info);
    ASSERT_TRUE(q) << q.status().toString();
    const uint32_t known[] = {kSectionTree,    kSectionGstacks,    kSectionHfDirectory,
                              kSectionHfData,  kSectionPalette,    kSectionMipmaps,
                              kSectionAttributes, kSectionGeoref,  kSectionMetadata, kSectionFeatures,
                              kSectionVariables, kSectionBrickDirectory, kSectionBrickData};
    // 1.0, or 1.1 with the features this library writes (FEAT): written back byte for byte.
    bool onlyKnown = info.minor == 0 || (info.minor == kFormatMinorFeatures && info.features != 0);
    for (const SectionInfo& s : info.sections) onlyKnown &= std::find(std::begin(known), std::end(known), s.id) != std::end(known);
    // Compact storage (spec §15.4, §15.5) is written back with the parts the file uses.
    WriteOptions wo;
    if (info.features & (kFeatureCompressed | kFeatureCodec6)) {
        wo.storage = WriteOptions::Storage::kCompact;
        wo.compressSections = info.features & kFeatureCompressed;
        wo.residualHeightfields = info.features & kFeatureCodec6;
        wo.threads = 1;
        // The vector of sections compressed in parts was written with parts of 4096 bytes.
        if (v.file.rfind("compact_parts_", 0) == 0) wo.compressionPartBytes = 4096;
    }
    if (!info.variables.empty()) {
        // Several variables: the whole dataset is written back byte for byte.
        auto ds = readDatasetMemory(bytes);
        ASSERT_TRUE(ds) << ds.status().toString();
        auto again = serialize(*ds, wo);
        ASSERT_TRUE(again) << again.status().toString();
        EXPECT_TRUE(onlyKnown);
        EXPECT_EQ(*again, bytes);
        return;
    }
    auto again = serialize(*q, wo);
    ASSERT_TRUE(again) << again.status().toString();
    if (onlyKnown) {
        EXPECT_EQ(*again, bytes);
        return;
    }
    // Content a 1.0 writer does not write (unknown sections, newer fields) is dropped; the
    // volume stays the same.
    auto back = readMemory(*again);
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_LT(again->size(), bytes.size());
    EXPECT_EQ(back->decode().value(), q->decode().value());
}

class InvalidVectorTest : public ::testing::TestWithParam<InvalidVector> {};

TEST_P(InvalidVectorTest, RejectedWithManifestCode) {
    const InvalidVector& v = GetParam();
    const std::string path = test::pathOf(v);
    const ReadOptions full = test::fullValidation();
    auto q = readFile(path, full);
    ASSERT_FALSE(q) << v.file << " was accepted";
    EXPECT_EQ(int(q.status().code()), v.code) << q.status().toString();
    EXPECT_EQ(errorCodeName(q.status().code()), v.codeName);
    EXPECT_FALSE(q.status().message().empty());

    auto fromMemory = readMemory(test::readBytes(path), full);
    ASSERT_FALSE(fromMemory);
    EXPECT_EQ(int(fromMemory.status().code()), v.code) << fromMemory.status().toString();
}

// Load checks and full validation split as the spec says (section 11): an invariant
// violation (of the tops, section 10, or of the MIPS texels) loads without full
// validation, and fails validateInvariant or verifyMipmaps; every other defect is found
// by the load checks, also without section checksums.
TEST_P(InvalidVectorTest, FoundByTheRightChecks) {
    const InvalidVector& v = GetParam();
    const auto bytes = test::readBytes(test::pathOf(v));
    ReadOptions load;
    load.verifyChecksums = v.code == int(ErrorCode::kChecksumMismatch);
    auto q = readMemory(bytes, load);
    if (v.code == int(ErrorCode::kInvariantViolation)) {
        ASSERT_TRUE(q) << q.status().toString();
        Status s = validateInvariant(*q);
        if (s && !q->sections().mipmaps.empty()) s = verifyMipmaps(*q);
        EXPECT_EQ(s.code(), ErrorCode::kInvariantViolation);
        return;
    }
    ASSERT_FALSE(q);
    EXPECT_EQ(int(q.status().code()), v.code) << q.status().toString();
}

// Planes too large to decode whole (width 2^32 - 1): load with full validation (bounded by
// the file's content, spec §13), then the manifest's voxels, mapped and from memory.
class SampledVectorTest : public ::testing::TestWithParam<test::SampledVector> {};

TEST_P(SampledVectorTest, SamplesMatchManifest) {
    const test::SampledVector& v = GetParam();
    const std::string path = test::pathOf(v);
    const ReadOptions ro = test::fullValidation();
    auto q = readFile(path, ro);
    ASSERT_TRUE(q) << q.status().toString();
    EXPECT_EQ(q->dims(), (Dims{v.w, v.h, v.d}));
    EXPECT_EQ(attrTypeName(q->type()), v.type);
    ASSERT_FALSE(v.samples.empty());
    auto fromMemory = readMemory(test::readBytes(path), ro);
    ASSERT_TRUE(fromMemory) << fromMemory.status().toString();
    for (const auto& s : v.samples) {
        EXPECT_EQ(q->sample(s.x, s.y, s.z).value(), s.value) << s.x << " " << s.y << " " << s.z;
        EXPECT_EQ(fromMemory->sample(s.x, s.y, s.z).value(), s.value);
        std::vector<ColumnRun> runs;
        ASSERT_TRUE(q->column(s.x, s.y, runs));
        bool found = false;
        for (const ColumnRun& r : runs) found |= r.bottom <= s.z && s.z < r.top && r.value == s.value;
        EXPECT_TRUE(found) << "column (" << s.x << ", " << s.y << ")";
    }
}

std::string sampledName(const ::testing::TestParamInfo<test::SampledVector>& i) { return test::stem(i.param.file); }
INSTANTIATE_TEST_SUITE_P(Vectors, SampledVectorTest, ::testing::ValuesIn(test::sampledVectors()), sampledName);

// Files of several variables (spec §15.2): every variable decodes to its VARIABLES hash,
// through readDataset and through readFile with ReadOptions::variable.
class VariableVectorTest : public ::testing::TestWithParam<test::VariableVector> {};

TEST_P(VariableVectorTest, EachVariableDecodesToItsHash) {
    const test::VariableVector& v = GetParam();
    const std::string path = test::kVectorDir + "/" + v.file;
    ReadOptions ro = test::fullValidation();
    FileInfo info;
    auto ds = readDataset(path, ro, &info);
    ASSERT_TRUE(ds) << ds.status().toString();
    ASSERT_LT(v.index, ds->variables.size());
    EXPECT_TRUE(info.features & kFeatureVariables);
    EXPECT_EQ(info.variables.size(), ds->variables.size());
    const Variable& var = ds->variables[v.index];
    EXPECT_EQ(var.name, v.name);
    EXPECT_EQ(attrTypeName(var.data.type()), v.type);
    EXPECT_EQ(var.data.georef().has_value(), ds->georef.has_value());
    EXPECT_TRUE(validateDataset(*ds));
    auto volume = var.data.decode();
    ASSERT_TRUE(volume) << volume.status().toString();
    EXPECT_EQ(test::sha256Hex(volume->data(), volume->byteSize()), v.sha256);
    ro.variable = v.name;
    auto one = readFile(path, ro);
    ASSERT_TRUE(one) << one.status().toString();
    EXPECT_EQ(one->decode().value(), *volume);
    ro.variable = "no such variable";
    auto none = readFile(path, ro);
    ASSERT_FALSE(none);
    EXPECT_EQ(none.status().code(), ErrorCode::kNotFound);
}

std::string variableName(const ::testing::TestParamInfo<test::VariableVector>& i) {
    return test::stem(i.param.file) + "_" + std::to_string(i.param.index);
}
INSTANTIATE_TEST_SUITE_P(Vectors, VariableVectorTest, ::testing::ValuesIn(test::variableVectors()), variableName);

std::string validName(const ::testing::TestParamInfo<ValidVector>& i) { return test::stem(i.param.file); }
std::string invalidName(const ::testing::TestParamInfo<InvalidVector>& i) { return test::stem(i.param.file); }

INSTANTIATE_TEST_SUITE_P(Vectors, ValidVectorTest, ::testing::ValuesIn(test::validVectors()), validName);
INSTANTIATE_TEST_SUITE_P(Vectors, InvalidVectorTest, ::testing::ValuesIn(test::invalidVectors()), invalidName);

TEST(Vectors, ManifestsAreComplete) {
    EXPECT_GE(test::validVectors().size(), 24u);
    EXPECT_GE(test::invalidVectors().size(), 116u);
    EXPECT_GE(test::variableVectors().size(), 2u);
    for (const auto& v : test::validVectors()) EXPECT_EQ(v.sha256.size(), 64u) << v.file;
}

}  // namespace
}  // namespace qs
