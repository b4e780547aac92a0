// Every representation × every test volume: bit-exact decode and box decodes, point
// samples equal to the dense volume, files that load back equal, and files that are cut
// short or altered rejected. Every representation supports u8, u16 and u32 volumes.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <random>

#include "qs/convert/representation.h"
#include "qs/io.h"
#include "test_support.h"

namespace qs::convert {
namespace {

Volume layered(Dims d, AttrType t, uint32_t layers, uint64_t seed, bool features = true) {
    test::LayeredParams p;
    p.dims = d;
    p.type = t;
    p.layers = layers;
    p.seed = seed;
    p.pinchOuts = p.fault = p.air = features;
    return test::makeLayered(p);
}

Volume filled(Dims d, AttrType t, uint32_t value) {
    Volume v = Volume::create({d, t, std::nullopt}).value();
    for (uint64_t i = 0; i < d.voxels(); ++i) v.set(i, value);
    return v;
}

// u32 values over the whole range (nearly all distinct): palettes beyond 16 bits,
// bit-cast values in OpenVDB, 33-bit Haar details.
Volume wideU32(Dims d, uint64_t seed) {
    std::mt19937_64 rng(seed);
    Volume v = Volume::create({d, AttrType::kU32, std::nullopt}).value();
    for (uint64_t i = 0; i < d.voxels(); ++i) v.set(i, i % 7 == 0 ? 0xFFFFFFFFu : uint32_t(rng()));
    return v;
}

struct VolumeCase {
    const char* name;
    Volume (*make)();
};

const std::vector<VolumeCase>& volumeCases() {
    static const std::vector<VolumeCase> k = {
        {"layered_u8", [] { return layered({37, 29, 24}, AttrType::kU8, 6, 3); }},
        {"layered_u16", [] { return layered({24, 20, 30}, AttrType::kU16, 6, 4); }},
        {"layered_u32", [] { return layered({20, 17, 19}, AttrType::kU32, 6, 5); }},
        {"layered_deep_odd", [] { return layered({33, 17, 65}, AttrType::kU8, 12, 6); }},
        {"layered_plain", [] { return layered({32, 32, 32}, AttrType::kU8, 5, 7, false); }},
        {"noise_u8", [] { return test::makeNoise({17, 9, 13}, AttrType::kU8, 3, 5); }},
        {"noise_u16", [] { return test::makeNoise({16, 16, 16}, AttrType::kU16, 3000, 6); }},
        {"noise_u32_wide", [] { return wideU32({50, 40, 36}, 7); }},
        {"constant", [] { return filled({16, 16, 16}, AttrType::kU8, 7); }},
        {"constant_u32_max", [] { return filled({9, 5, 7}, AttrType::kU32, 0xFFFFFFFFu); }},
        {"single_voxel", [] { return filled({1, 1, 1}, AttrType::kU16, 42); }},
        {"column_1xNxD", [] { return layered({1, 19, 23}, AttrType::kU8, 5, 8); }},
        {"column_Nx1xD", [] { return layered({21, 1, 17}, AttrType::kU16, 5, 9); }},
        {"plane_NxMx1", [] { return test::makeNoise({19, 13, 1}, AttrType::kU8, 4, 10); }},
        {"tiny_odd", [] { return layered({5, 3, 7}, AttrType::kU8, 3, 11); }},
    };
    return k;
}

const Volume& volumeFor(size_t i) {
    static std::map<size_t, Volume> cache;
    auto it = cache.find(i);
    if (it == cache.end()) it = cache.emplace(i, volumeCases()[i].make()).first;
    return it->second;
}

Volume crop(const Volume& v, const Box& b) {
    Volume out = Volume::create({b.dims(), v.type(), v.desc().nodata}).value();
    uint64_t i = 0;
    for (uint32_t z = b.z0; z < b.z1; ++z)
        for (uint32_t y = b.y0; y < b.y1; ++y)
            for (uint32_t x = b.x0; x < b.x1; ++x) out.set(i++, v.at(x, y, z));
    return out;
}

std::vector<Box> testBoxes(const Dims& d, uint64_t seed) {
    std::vector<Box> boxes = {
        {0, 0, 0, d.w, d.h, d.d},
        {0, 0, 0, 1, 1, 1},
        {d.w - 1, d.h - 1, d.d - 1, d.w, d.h, d.d},
        {0, 0, d.d / 2, d.w, d.h, d.d / 2 + 1},                 // one plane
        {d.w / 2, 0, 0, d.w / 2 + 1, d.h, d.d},                 // one yz slice
        {d.w / 3, d.h / 3, 0, d.w / 3 + 1, d.h / 3 + 1, d.d},  // one column
    };
    std::mt19937_64 rng(seed);
    auto range = [&](uint32_t n, uint32_t& a, uint32_t& b) {
        a = uint32_t(rng() % n);
        b = a + 1 + uint32_t(rng() % (n - a));
    };
    for (int i = 0; i < 12; ++i) {
        Box b;
        range(d.w, b.x0, b.x1);
        range(d.h, b.y0, b.y1);
        range(d.d, b.z0, b.z1);
        boxes.push_back(b);
    }
    return boxes;
}

std::unique_ptr<Representation> make(const std::string& name) {
    auto r = makeRepresentation(name);
    EXPECT_TRUE(r) << r.status().toString();
    return std::move(*r);
}

bool isBaselineFile(const std::string& name) { return name != "openvdb" && name != "quadstack"; }

class RepresentationTest : public ::testing::TestWithParam<std::tuple<std::string, size_t>> {
protected:
    void SetUp() override {
        mName = std::get<0>(GetParam());
        mVolume = &volumeFor(std::get<1>(GetParam()));
        mRep = make(mName);
        ASSERT_TRUE(mRep);
        Status s = mRep->build(mVolume->view());
        ASSERT_TRUE(s) << s.toString();
    }
    std::string mName;
    const Volume* mVolume = nullptr;
    std::unique_ptr<Representation> mRep;
};

TEST_P(RepresentationTest, DecodeIsBitExact) {
    EXPECT_EQ(mRep->name(), mName);
    EXPECT_EQ(mRep->dims(), mVolume->dims());
    EXPECT_EQ(mRep->desc().type, mVolume->type());
    EXPECT_GE(mRep->buildSeconds(), 0.0);
    auto back = mRep->decode();
    ASSERT_TRUE(back) << back.status().toString();
    const auto diff = firstDifference(mVolume->view(), back->view());
    EXPECT_FALSE(diff) << "first difference at voxel " << *diff;
}

TEST_P(RepresentationTest, BoxDecodesMatchCrops) {
    for (const Box& b : testBoxes(mVolume->dims(), 17)) {
        auto got = mRep->decodeBox(b);
        ASSERT_TRUE(got) << got.status().toString();
        const auto diff = firstDifference(crop(*mVolume, b).view(), got->view());
        EXPECT_FALSE(diff) << "box [" << b.x0 << "," << b.x1 << ")x[" << b.y0 << "," << b.y1 << ")x[" << b.z0 << ","
                           << b.z1 << "): first difference at " << *diff;
    }
    const Dims& d = mVolume->dims();
    std::vector<uint8_t> small(4);
    EXPECT_EQ(mRep->decodeBoxInto({0, 0, 0, d.w + 1, 1, 1}, small.data(), small.size()).code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(mRep->decodeBoxInto({0, 0, 0, 0, 1, 1}, small.data(), small.size()).code(), ErrorCode::kOutOfRange);
    EXPECT_EQ(mRep->decodeBoxInto({0, 0, 0, 1, 1, 1}, small.data(), small.size()).code(),
              attrBytes(mVolume->type()) == 4 ? ErrorCode::kOk : ErrorCode::kInvalidArgument);
}

TEST_P(RepresentationTest, PointSamplesMatchTheVolume) {
    const Dims& d = mVolume->dims();
    EXPECT_EQ(mRep->sample(d.w, 0, 0).status().code(),
              mRep->supportsRandomAccess() ? ErrorCode::kOutOfRange : ErrorCode::kUnsupported);
    if (!mRep->supportsRandomAccess()) {
        EXPECT_EQ(mRep->sample(0, 0, 0).status().code(), ErrorCode::kUnsupported);
        // Still correct, at the price of a decompression per call.
        EXPECT_EQ(mRep->sampleUnchecked(0, 0, 0), mVolume->at(0, 0, 0));
        EXPECT_EQ(mRep->sampleUnchecked(d.w - 1, d.h - 1, d.d - 1), mVolume->at(d.w - 1, d.h - 1, d.d - 1));
        return;
    }
    uint64_t mismatches = 0;
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x)
                if (mRep->sampleUnchecked(x, y, z) != mVolume->at(x, y, z) && mismatches++ < 5)
                    ADD_FAILURE() << "voxel (" << x << ", " << y << ", " << z << "): " << mRep->sampleUnchecked(x, y, z)
                                  << " != " << mVolume->at(x, y, z);
    EXPECT_EQ(mismatches, 0u);
    auto s = mRep->sample(d.w - 1, d.h - 1, d.d - 1);
    ASSERT_TRUE(s);
    EXPECT_EQ(*s, mVolume->at(d.w - 1, d.h - 1, d.d - 1));
}

TEST_P(RepresentationTest, SavedFileLoadsBackEqual) {
    const std::string path = ::testing::TempDir() + "/rep_" + mName + "_" + std::to_string(std::get<1>(GetParam()));
    ASSERT_TRUE(mRep->save(path));
    auto fileBytes = mRep->fileBytes();
    ASSERT_TRUE(fileBytes) << fileBytes.status().toString();
    EXPECT_EQ(std::filesystem::file_size(path), *fileBytes);
    if (isBaselineFile(mName)) {
        EXPECT_EQ(*fileBytes, mRep->memoryBytes() + 64);  // header + payload = memory
    }
    EXPECT_GT(mRep->memoryBytes(), 0u);

    auto loaded = readRepresentation(path);
    ASSERT_TRUE(loaded) << loaded.status().toString();
    EXPECT_EQ((*loaded)->name(), mName);
    EXPECT_EQ((*loaded)->dims(), mVolume->dims());
    if (mName != "openvdb") {
        EXPECT_EQ((*loaded)->memoryBytes(), mRep->memoryBytes());
    }
    auto back = (*loaded)->decode();
    ASSERT_TRUE(back) << back.status().toString();
    EXPECT_FALSE(firstDifference(mVolume->view(), back->view()));
    if ((*loaded)->supportsRandomAccess()) {
        std::mt19937_64 rng(3);
        const Dims& d = mVolume->dims();
        for (int i = 0; i < 300; ++i) {
            const uint32_t x = uint32_t(rng() % d.w), y = uint32_t(rng() % d.h), z = uint32_t(rng() % d.d);
            ASSERT_EQ((*loaded)->sampleUnchecked(x, y, z), mVolume->at(x, y, z)) << x << " " << y << " " << z;
        }
    }
    // Deterministic bytes (OpenVDB files carry a random UUID).
    if (mName != "openvdb") {
        EXPECT_EQ((*loaded)->serialize().value(), mRep->serialize().value());
    }
    std::filesystem::remove(path);
}

TEST_P(RepresentationTest, DamagedFilesAreRejected) {
    auto bytes = mRep->serialize();
    ASSERT_TRUE(bytes);
    const std::vector<uint8_t>& b = *bytes;
    auto fresh = make(mName);
    // Prefixes: all of them for small files, a spread of lengths for larger ones (every
    // OpenVDB parse is costly, so fewer there).
    const size_t step = mName == "openvdb" ? std::max<size_t>(1, b.size() / 16) : b.size() <= 4096 ? 1 : b.size() / 1024;
    for (size_t n = 0; n < b.size(); n += step)
        EXPECT_FALSE(fresh->load(std::span(b.data(), n))) << "prefix of " << n << " of " << b.size() << " bytes accepted";
    EXPECT_FALSE(fresh->hasData());
    if (isBaselineFile(mName)) {  // the payload checksum catches any change
        std::vector<uint8_t> flipped = b;
        flipped[64 + (b.size() - 64) / 2] ^= 0x10;
        EXPECT_FALSE(fresh->load(flipped)) << "a flipped bit was accepted";
        flipped = b;
        flipped.back() ^= 0x01;
        EXPECT_FALSE(fresh->load(flipped)) << "a flipped last byte was accepted";
    }
    Status ok = fresh->load(b);
    EXPECT_TRUE(ok) << ok.toString();
}

std::vector<std::string> allNames() {
    std::vector<std::string> n;
    for (std::string_view s : representationNames()) n.emplace_back(s);
    return n;
}

std::string caseName(const ::testing::TestParamInfo<std::tuple<std::string, size_t>>& info) {
    return std::get<0>(info.param) + "_" + volumeCases()[std::get<1>(info.param)].name;
}

INSTANTIATE_TEST_SUITE_P(AllVolumes, RepresentationTest,
                         ::testing::Combine(::testing::ValuesIn(allNames()),
                                            ::testing::Range(size_t(0), volumeCases().size())),
                         caseName);

// A bigger volume: point samples at many random voxels, the same for every representation.
class RepresentationLargeTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RepresentationLargeTest, RandomSamplesMatch) {
    static const Volume v = layered({96, 80, 64}, AttrType::kU8, 10, 21);
    auto rep = make(GetParam());
    ASSERT_TRUE(rep->build(v.view()));
    auto back = rep->decode();
    ASSERT_TRUE(back);
    EXPECT_FALSE(firstDifference(v.view(), back->view()));
    if (!rep->supportsRandomAccess()) GTEST_SKIP() << GetParam() << " offers no random access";
    std::mt19937_64 rng(99);
    const Dims& d = v.dims();
    for (int i = 0; i < 50000; ++i) {
        const uint32_t x = uint32_t(rng() % d.w), y = uint32_t(rng() % d.h), z = uint32_t(rng() % d.d);
        ASSERT_EQ(rep->sampleUnchecked(x, y, z), v.at(x, y, z)) << "voxel (" << x << ", " << y << ", " << z << ")";
    }
}

INSTANTIATE_TEST_SUITE_P(All, RepresentationLargeTest, ::testing::ValuesIn(allNames()),
                         [](const auto& info) { return info.param; });

TEST(Representation, FactoryAndIdentification) {
    auto bad = makeRepresentation("pyramid");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.status().code(), ErrorCode::kNotFound);
    EXPECT_NE(bad.status().message().find("octree"), std::string::npos) << bad.status().message();

    const Volume v = layered({9, 8, 7}, AttrType::kU8, 3, 1);
    for (const std::string& name : allNames()) {
        auto rep = make(name);
        EXPECT_FALSE(rep->hasData());
        EXPECT_EQ(rep->decode().status().code(), ErrorCode::kInvalidArgument);
        ASSERT_TRUE(rep->build(v.view()));
        const auto bytes = rep->serialize().value();
        auto id = identifyRepresentation(std::span(bytes.data(), std::min<size_t>(16, bytes.size())));
        ASSERT_TRUE(id) << id.status().toString();
        EXPECT_EQ(*id, name);
        // Another representation refuses the file.
        auto other = make(name == "dense" ? "sbr" : "dense");
        EXPECT_FALSE(other->load(bytes));
    }
    const uint8_t junk[16] = {'n', 'o', 't', ' ', 'a', ' ', 'f', 'i', 'l', 'e'};
    EXPECT_EQ(identifyRepresentation(junk).status().code(), ErrorCode::kBadMagic);
}

TEST(Representation, BuildRejectsBadVolumes) {
    auto rep = make("octree");
    EXPECT_FALSE(rep->build(VolumeView(nullptr, {{0, 4, 4}, AttrType::kU8, std::nullopt})));
    EXPECT_FALSE(rep->hasData());
}

}  // namespace
}  // namespace qs::convert
