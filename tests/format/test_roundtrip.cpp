// Write -> mapped read -> decode is bit-exact for the volumes of the core tests, and the
// written bytes are deterministic: the same input gives the same file, whatever the
// thread count of the build (format-spec/quadstack-format.md §1.2).
#include <gtest/gtest.h>

#include <cstdio>

#include "qs/qs.h"
#include "test_support.h"

namespace qs {
namespace {

struct Case {
    const char* name;
    Volume volume;
};

std::vector<Case> cases() {
    std::vector<Case> out;
    test::LayeredParams p;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        p.seed = seed;
        out.push_back({"layered", test::makeLayered(p)});
    }
    p = {};
    p.dims = {40, 23, 31};
    out.push_back({"layered_40x23x31", test::makeLayered(p)});
    p.dims = {9, 7, 12};
    p.type = AttrType::kU16;
    out.push_back({"layered_u16", test::makeLayered(p)});
    p.type = AttrType::kU32;
    out.push_back({"layered_u32", test::makeLayered(p)});
    out.push_back({"noise", test::makeNoise({17, 9, 13}, AttrType::kU8, 3, 5)});
    return out;
}

TEST(RoundTrip, WriteMapDecodeIsBitExactAndDeterministic) {
    const std::string path = ::testing::TempDir() + "/roundtrip.qs";
    for (const Case& c : cases()) {
        SCOPED_TRACE(c.name);
        BuildOptions one, two;
        one.threads = 1;
        two.threads = 2;
        auto q = buildQuadStack(c.volume.view(), one);
        ASSERT_TRUE(q) << q.status().toString();
        ASSERT_TRUE(writeFile(*q, path));
        ReadOptions full;
        full.checkInvariant = true;
        auto mapped = readFile(path, full);
        ASSERT_TRUE(mapped) << mapped.status().toString();
        auto back = mapped->decode();
        ASSERT_TRUE(back);
        EXPECT_FALSE(firstDifference(c.volume.view(), back->view()).has_value());

        const auto bytes = serialize(*q).value();
        EXPECT_EQ(serialize(*q).value(), bytes);
        EXPECT_EQ(serialize(*mapped).value(), bytes);
        EXPECT_EQ(serialize(buildQuadStack(c.volume.view(), two).value()).value(), bytes);
    }
    std::remove(path.c_str());
}

}  // namespace
}  // namespace qs
