#include <gtest/gtest.h>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

void expectRoundTrip(const Volume& v, const BuildOptions& opt = {}) {
    BuildStats st;
    auto q = buildQuadStack(v.view(), opt, &st);
    ASSERT_TRUE(q) << q.status().toString();
    ASSERT_TRUE(validateStructure(*q)) << validateStructure(*q).toString();
    Status inv = validateInvariant(*q);
    ASSERT_TRUE(inv) << inv.toString();
    auto back = q->decode();
    ASSERT_TRUE(back) << back.status().toString();
    auto diff = firstDifference(v.view(), back->view());
    ASSERT_FALSE(diff.has_value()) << "first difference at voxel " << *diff;
    EXPECT_EQ(st.totalBytes, q->coreBytes());
}

TEST(Core, LayeredRoundTrip) {
    test::LayeredParams p;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        p.seed = seed;
        expectRoundTrip(test::makeLayered(p));
    }
}

TEST(Core, NoiseRoundTrip) {
    expectRoundTrip(test::makeNoise({17, 9, 13}, AttrType::kU8, 3, 5));
}

}  // namespace
}  // namespace qs

namespace qs {
namespace {

TEST(Io, WriteReadRoundTrip) {
    test::LayeredParams p;
    p.dims = {40, 23, 31};
    Volume v = test::makeLayered(p);
    auto q = buildQuadStack(v.view()).value();
    AttributeTable t;
    t.set({1, "sand", {200, 180, 90, 255}, {{"lith", "s"}}});
    q.setAttributes(t);
    q.setGeoref(Georeference::fromOriginSpacing({1000, 2000, -50}, {100, 100, 0.5}));
    q.setMetadata("{\"creator\":\"test\"}");
    const std::string path = ::testing::TempDir() + "/rt.qs";
    ASSERT_TRUE(writeFile(q, path));
    auto r = readFile(path);
    ASSERT_TRUE(r) << r.status().toString();
    auto back = r->decode().value();
    EXPECT_FALSE(firstDifference(v.view(), back.view()).has_value());
    EXPECT_EQ(r->attributes(), t);
    EXPECT_EQ(*r->georef(), *q.georef());
    EXPECT_EQ(r->metadata(), q.metadata());
    auto b1 = serialize(q).value(), b2 = serialize(*r).value();
    EXPECT_EQ(b1, b2);
}

TEST(Io, EveryPrefixRejected) {
    Volume v = test::makeLayered({{9, 7, 12}, AttrType::kU16, 4, 3, true, true, true, 3});
    auto bytes = serialize(buildQuadStack(v.view()).value()).value();
    for (size_t n = 0; n < bytes.size(); ++n) {
        auto r = readMemory(std::span(bytes.data(), n));
        EXPECT_FALSE(r) << "prefix of " << n << " bytes accepted";
    }
    EXPECT_TRUE(readMemory(bytes));
}

}  // namespace
}  // namespace qs
