// The Embree B-rep baseline against the voxel ray casters in surface mode: every pixel is
// a hit in both or a miss in both, with depths within one voxel and (where the same face
// is hit) the same colour; the mesh follows the transfer function and the clip box.
#include <gtest/gtest.h>

#include "qs/convert/embree.h"
#include "render_fixtures.h"

namespace qs::test {
namespace {

class EmbreeMatch : public ::testing::TestWithParam<std::string> {};

TEST_P(EmbreeMatch, SurfaceDepthWithinOneVoxel) {
    const RenderCase& c = renderCase(GetParam());
    const convert::Representation& qs = renderRepresentation(GetParam(), "quadstack");
    uint64_t compared = 0, sameColour = 0, hits = 0;
    // One mesh per shown set and clip box (the views and opacities share one).
    std::vector<std::unique_ptr<convert::EmbreeScene>> scenes;
    for (const RenderVariant& v : renderVariants(c)) {
        if (v.settings.mode != RenderMode::kSurface || v.label.rfind("inside", 0) == 0) continue;  // eye outside
        convert::EmbreeScene* scene = nullptr;
        for (auto& e : scenes)
            if (e->matches(v.settings)) scene = e.get();
        if (!scene) {
            auto built = convert::EmbreeScene::build(c.volume, v.settings.tf, v.settings.clip, 1);
            ASSERT_TRUE(built) << built.status().message();
            scenes.push_back(std::move(*built));
            scene = scenes.back().get();
        }
        auto want = qs.render(v.settings);
        auto got = scene->render(v.settings);
        ASSERT_TRUE(want) << want.status().message();
        ASSERT_TRUE(got) << got.status().message();
        const ImageDiff d = compareImages(*got, want->image, 2.0f, 1.0f);
        EXPECT_EQ(d.pixels, 0u) << GetParam() << ", " << v.label << ": Embree depth differs by more than a voxel in "
                                << d.pixels << " pixels, first at " << d.first;
        const ImageDiff exact = compareImages(*got, want->image, 0.0f, 1.0f);
        compared += want->image.depth.size();
        sameColour += want->image.depth.size() - exact.pixels;
        for (float z : want->image.depth) hits += std::isfinite(z);
    }
    if (GetParam() != "noise") {
        EXPECT_GT(hits, 0u);
    }
    // Away from face edges the same face is hit: nearly every colour is identical.
    EXPECT_GE(double(sameColour), 0.97 * double(compared)) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Cases, EmbreeMatch, ::testing::ValuesIn(renderCaseNames()), renderCaseTestName);

TEST(Embree, RefusesOtherSettingsThanItsMesh) {
    const RenderCase& c = renderCase("strata");
    RenderSettings s = renderVariants(c).front().settings;
    auto scene = convert::EmbreeScene::build(c.volume, s.tf, s.clip, 1);
    ASSERT_TRUE(scene);
    EXPECT_GT((*scene)->triangleCount(), 0u);
    EXPECT_GT((*scene)->memoryBytes(), (*scene)->triangleCount() * 12);
    RenderSettings composite = s;
    composite.mode = RenderMode::kComposite;
    EXPECT_EQ((*scene)->render(composite).status().code(), ErrorCode::kUnsupported);
    RenderSettings hidden = s;
    hidden.tf.hide(1);
    EXPECT_EQ((*scene)->render(hidden).status().code(), ErrorCode::kInvalidArgument);
    RenderSettings clipped = s;
    clipped.clip = Box{1, 1, 1, 5, 5, 5};
    EXPECT_EQ((*scene)->render(clipped).status().code(), ErrorCode::kInvalidArgument);
    RenderSettings recoloured = s;
    TfEntry e = recoloured.tf.lookup(1);
    e.rgb = {1, 0, 0};
    recoloured.tf.set(1, e);
    EXPECT_TRUE((*scene)->render(recoloured));
}

}  // namespace
}  // namespace qs::test
