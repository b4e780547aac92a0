// End to end: the test volumes round-trip bit-exact through build, file and decode with
// every codec setting, and the size breakdown adds up.
#include <gtest/gtest.h>

#include <string>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

struct Setting {
    const char* name;
    CodecChoice codec;
    uint32_t blockSize;
};
const Setting kSettings[] = {{"auto", CodecChoice::kAuto, 0},   {"raw", CodecChoice::kRaw, 0},
                             {"block", CodecChoice::kBlock, 0}, {"block4", CodecChoice::kBlock, 4},
                             {"block8", CodecChoice::kBlock, 8}, {"block16", CodecChoice::kBlock, 16}};

std::vector<Volume> testVolumes() {
    std::vector<Volume> vs;
    test::LayeredParams p;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        p.seed = seed;
        vs.push_back(test::makeLayered(p));
    }
    vs.push_back(test::makeLayered({{40, 23, 31}, AttrType::kU16, 6, 5, true, true, true, 2}));
    vs.push_back(test::makeLayered({{9, 7, 12}, AttrType::kU16, 4, 3, true, true, true, 3}));
    vs.push_back(test::makeLayered({{37, 29, 24}, AttrType::kU8, 6, 5, true, true, true, 11}));
    vs.push_back(test::makeLayered({{21, 34, 40}, AttrType::kU32, 7, 4, true, false, true, 5}));
    vs.push_back(test::makeLayered({{70, 1, 33}, AttrType::kU8, 5, 5, true, true, false, 8}));
    vs.push_back(test::makeNoise({17, 9, 13}, AttrType::kU8, 3, 5));
    vs.push_back(test::makeManyRuns({23, 19, 300}, AttrType::kU16, 4));
    vs.push_back(test::makeConstant({13, 17, 5}, AttrType::kU8, 9));
    return vs;
}

class EndToEnd : public ::testing::TestWithParam<int> {};

TEST_P(EndToEnd, VolumesRoundTripBitExact) {
    const Setting& s = kSettings[GetParam()];
    for (const Volume& v : testVolumes()) {
        BuildOptions o;
        o.heightfields.codec = s.codec;
        o.heightfields.blockSize = s.blockSize;
        BuildStats st;
        auto q = buildQuadStack(v.view(), o, &st);
        ASSERT_TRUE(q) << q.status().toString();
        ASSERT_TRUE(ensureMipmaps(*q));
        auto back = readMemory(serialize(*q).value());
        ASSERT_TRUE(back) << back.status().toString();
        ASSERT_TRUE(validateInvariant(*back));
        auto decoded = back->decode().value();
        auto diff = firstDifference(v.view(), decoded.view());
        ASSERT_FALSE(diff.has_value()) << s.name << ": first difference at voxel " << *diff;
        // Every codec the setting allows, and only those.
        for (uint32_t c = 2; c <= 4; ++c)
            if (st.codecCount[c]) {
                if (s.codec == CodecChoice::kRaw) { EXPECT_NE(c, 4u); }
                if (s.codec == CodecChoice::kBlock) { EXPECT_EQ(c, 4u); }
            }
        if (s.blockSize)
            for (uint32_t p = 2; p <= 4; ++p)
                if (st.blockSizeCount[p]) { EXPECT_EQ(1u << p, s.blockSize); }
        // The breakdown adds up to the sections.
        const SizeBreakdown b = sizeBreakdown(*back).value();
        EXPECT_EQ(b.payloads, b.blockHeaders + b.blockAnchors + b.blockResiduals + b.rawSamples + b.padding);
        EXPECT_EQ(b.total(), back->coreBytes() + back->sections().mipmaps.size());
        EXPECT_EQ(b.heightfieldsRaw, st.rawHeightfieldBytes);
        EXPECT_EQ(b.samples, st.heightfieldSamples);
    }
}

INSTANTIATE_TEST_SUITE_P(Codecs, EndToEnd, ::testing::Range(0, int(std::size(kSettings))),
                         [](const ::testing::TestParamInfo<int>& i) { return std::string(kSettings[i.param].name); });

TEST(EndToEnd, AutoIsNeverLargerThanRawOrBlock) {
    for (const Volume& v : testVolumes()) {
        uint64_t bytes[std::size(kSettings)];
        for (size_t i = 0; i < std::size(kSettings); ++i) {
            BuildOptions o;
            o.brickLeaves = false;  // the same heightfields under every codec
            o.heightfields.codec = kSettings[i].codec;
            o.heightfields.blockSize = kSettings[i].blockSize;
            BuildStats st;
            ASSERT_TRUE(buildQuadStack(v.view(), o, &st));
            bytes[i] = st.heightfieldDataBytes;
        }
        for (size_t i = 1; i < std::size(kSettings); ++i) EXPECT_LE(bytes[0], bytes[i]) << kSettings[i].name;
        for (size_t i = 3; i < std::size(kSettings); ++i) EXPECT_LE(bytes[2], bytes[i]) << kSettings[i].name;
    }
}

}  // namespace
}  // namespace qs
