// The reader on damaged input (format-spec/quadstack-format.md §16): every prefix of
// every valid vector is rejected as truncated; every single-bit flip is rejected when
// checksums are verified (every byte of a file is covered by a checksum or checked);
// with section checksums off, whatever still loads answers sample, column, decode and
// validation without reading out of bounds. qs_format_asan_tests runs this file under
// AddressSanitizer and UndefinedBehaviorSanitizer.
#include <gtest/gtest.h>

#include <memory>

#include "qs/qs.h"
#include "vectors.h"

namespace qs {
namespace {

using test::ValidVector;

// Reads `bytes` in place (no copy: the prefix and flip loops stay linear).
Expected<QuadStack> readInPlace(const std::shared_ptr<std::vector<uint8_t>>& bytes, size_t size,
                                const ReadOptions& options) {
    return readMemory(std::span<const uint8_t>(bytes->data(), size), options, nullptr, bytes);
}

// Every query on a file that loaded, whatever its content. Returns a value derived from
// the answers so that nothing is optimised away.
uint64_t exercise(const QuadStack& q) {
    uint64_t acc = 0;
    const Dims& d = q.dims();
    if (d.voxels() <= (uint64_t(1) << 22)) {
        auto v = q.decode(1);
        EXPECT_TRUE(v) << v.status().toString();
        if (v) acc += v->byteSize();
    }
    std::vector<ColumnRun> runs;
    for (uint32_t y = 0; y < d.h && y < 64; ++y)
        for (uint32_t x = 0; x < d.w && x < 64; ++x) {
            EXPECT_TRUE(q.column(x, y, runs));
            for (const ColumnRun& r : runs) acc += r.value + r.top;
        }
    uint64_t s = 12345;
    for (int i = 0; i < 256; ++i) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        const uint32_t x = uint32_t((s >> 20) % d.w), y = uint32_t((s >> 30) % d.h), z = uint32_t((s >> 40) % d.d);
        acc += q.sample(x, y, z).value();
    }
    acc += q.sample(d.w - 1, d.h - 1, d.d - 1).value();
    acc += uint64_t(validateInvariant(q, 1).code());
    acc += summarize(q).totalBytes;
    return acc;
}

struct Region {
    uint64_t begin, end;
    bool section;  // covered by a section checksum (else by the header checksum or a padding check)
};

std::vector<Region> regionsOf(const std::vector<uint8_t>& bytes) {
    FileInfo info;
    EXPECT_TRUE(readMemory(bytes, {}, &info));
    std::vector<Region> out{{0, kHeaderSize, false},
                            {kHeaderSize, kHeaderSize + uint64_t(kDirectoryEntrySize) * info.sections.size(), false}};
    uint64_t end = out.back().end;
    for (const SectionInfo& s : info.sections) {
        if (s.offset > end) out.push_back({end, s.offset, false});  // padding
        if (s.size) out.push_back({s.offset, s.offset + s.size, true});
        end = s.offset + s.size;
    }
    return out;
}

class RobustnessTest : public ::testing::TestWithParam<ValidVector> {
protected:
    void SetUp() override {
        mBytes = std::make_shared<std::vector<uint8_t>>(test::readBytes(test::kVectorDir + "/" + GetParam().file));
        ASSERT_FALSE(mBytes->empty());
    }

    // Flips bit `bit` of byte `at`, reads with and without section checksums, restores.
    void flip(uint64_t at, int bit, bool inSection) {
        std::vector<uint8_t>& b = *mBytes;
        b[size_t(at)] ^= uint8_t(1u << bit);
        ReadOptions verify;
        auto checked = readInPlace(mBytes, b.size(), verify);
        EXPECT_FALSE(checked) << "flip of bit " << bit << " at offset " << at << " accepted";
        if (!checked && inSection) {
            EXPECT_EQ(checked.status().code(), ErrorCode::kChecksumMismatch);
        }
        ReadOptions unchecked;
        unchecked.verifyChecksums = false;
        auto q = readInPlace(mBytes, b.size(), unchecked);
        if (q) {
            EXPECT_TRUE(inSection) << "flip outside the sections at offset " << at << " accepted without checksums";
            mAcc += exercise(*q);
            ++mLoaded;
        } else {
            EXPECT_NE(q.status().code(), ErrorCode::kOk);
            EXPECT_FALSE(q.status().message().empty());
        }
        b[size_t(at)] ^= uint8_t(1u << bit);
    }

    std::shared_ptr<std::vector<uint8_t>> mBytes;
    uint64_t mAcc = 0, mLoaded = 0;
};

TEST_P(RobustnessTest, EveryPrefixIsTruncated) {
    for (size_t n = 0; n < mBytes->size(); ++n) {
        auto q = readInPlace(mBytes, n, {});
        ASSERT_FALSE(q) << "prefix of " << n << " bytes accepted";
        ASSERT_EQ(q.status().code(), ErrorCode::kTruncated) << "prefix of " << n << ": " << q.status().toString();
    }
    EXPECT_TRUE(readInPlace(mBytes, mBytes->size(), {}));
}

// 48 seeded single-bit flips in every region: the header, the directory, each padding
// run and each section.
TEST_P(RobustnessTest, BitFlipsAreDetectedOrHarmless) {
    uint64_t s = 0x5EED;
    for (const Region& r : regionsOf(*mBytes))
        for (int i = 0; i < 48; ++i) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            const uint64_t at = r.begin + (s >> 24) % (r.end - r.begin);
            flip(at, int((s >> 8) % 8), r.section);
        }
    RecordProperty("loaded_without_checksums", std::to_string(mLoaded));
    EXPECT_NE(mAcc, 1u);  // keeps the queries' answers alive
}

// Every bit of the spec's example file, flipped one at a time.
TEST(Robustness, EveryBitOfTheTinyVector) {
    const std::string path = test::kVectorDir + "/tiny_3x2x4_u8.qs";
    auto bytes = std::make_shared<std::vector<uint8_t>>(test::readBytes(path));
    const auto regions = regionsOf(*bytes);
    uint64_t loaded = 0, acc = 0;
    for (const Region& r : regions)
        for (uint64_t at = r.begin; at < r.end; ++at)
            for (int bit = 0; bit < 8; ++bit) {
                (*bytes)[size_t(at)] ^= uint8_t(1u << bit);
                EXPECT_FALSE(readInPlace(bytes, bytes->size(), {})) << "bit " << bit << " at " << at;
                ReadOptions unchecked;
                unchecked.verifyChecksums = false;
                if (auto q = readInPlace(bytes, bytes->size(), unchecked)) {
                    EXPECT_TRUE(r.section) << "bit " << bit << " at " << at;
                    acc += exercise(*q);
                    ++loaded;
                }
                (*bytes)[size_t(at)] ^= uint8_t(1u << bit);
            }
    EXPECT_GT(loaded, 0u);  // some heightfield and palette flips do load without checksums
    EXPECT_NE(acc, 1u);
}

std::string name(const ::testing::TestParamInfo<ValidVector>& i) { return test::stem(i.param.file); }
INSTANTIATE_TEST_SUITE_P(Vectors, RobustnessTest, ::testing::ValuesIn(test::validVectors()), name);

}  // namespace
}  // namespace qs
