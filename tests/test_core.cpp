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
