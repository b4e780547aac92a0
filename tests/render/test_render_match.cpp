// The QuadStack ray caster against the dense 3D DDA, and the octree, gigavoxels and block444 ray
// casters against the dense one, on every dataset family at a small scale and on u16 / u32
// volumes: the five standard views in both modes, layers hidden, opacities overridden, a
// clip box and the eye inside the volume. qs/render.h defines the image so that these
// agree bit for bit (every segment boundary is the same float crossing, runs are
// integrated in one step in every implementation), so the comparison is exact.
#include <gtest/gtest.h>

#include "render_fixtures.h"

namespace qs::test {
namespace {

class RenderMatch : public ::testing::TestWithParam<std::string> {};

void expectSameImages(const std::string& caseName, const std::string& repr) {
    const RenderCase& c = renderCase(caseName);
    const convert::Representation& dense = renderRepresentation(caseName, "dense");
    const convert::Representation& other = renderRepresentation(caseName, repr);
    uint64_t shownPixels = 0;
    for (const RenderVariant& v : renderVariants(c)) {
        auto want = dense.render(v.settings);
        auto got = other.render(v.settings);
        ASSERT_TRUE(want) << want.status().message();
        ASSERT_TRUE(got) << got.status().message();
        const ImageDiff d = compareImages(got->image, want->image, 0.0f, 0.0f);
        EXPECT_EQ(d.pixels, 0u) << caseName << ", " << v.label << ": " << repr << " differs from dense in " << d.pixels
                                << " pixels (max colour difference " << d.maxColour << "), first at " << d.first;
        for (float z : want->image.depth) shownPixels += std::isfinite(z);
    }
    // The sweep must show something: a comparison of empty images checks nothing.
    if (caseName != "noise") {
        EXPECT_GT(shownPixels, 0u) << caseName;
    }
}

TEST_P(RenderMatch, QuadStackEqualsDenseDda) { expectSameImages(GetParam(), "quadstack"); }
TEST_P(RenderMatch, OctreeEqualsDenseDda) { expectSameImages(GetParam(), "octree"); }
TEST_P(RenderMatch, Block444EqualsDenseDda) { expectSameImages(GetParam(), "block444"); }
TEST_P(RenderMatch, GigaVoxelsEqualsDenseDda) { expectSameImages(GetParam(), "gigavoxels"); }

INSTANTIATE_TEST_SUITE_P(Cases, RenderMatch, ::testing::ValuesIn(renderCaseNames()), renderCaseTestName);

}  // namespace
}  // namespace qs::test
