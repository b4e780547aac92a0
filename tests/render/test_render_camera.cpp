// The display-space camera (qs/render.h "Camera"): a scale per axis maps display-space rays
// to voxel space. Unit scale is the unscaled camera bit for bit, a uniform power-of-two
// scale changes no bit either (every division by it is exact), and a vertical scale makes
// the model taller in the image.
#include <gtest/gtest.h>

#include "render_fixtures.h"

namespace qs::test {
namespace {

RenderSettings sideView(const Dims& d, const std::array<double, 3>& scale) {
    RenderSettings s;
    s.width = 96;
    s.height = 96;
    s.threads = 1;
    s.camera = orbitCamera(d, scale, 20, 0, 1.0);
    return s;
}

// Rows and columns of the image that show something.
std::pair<uint32_t, uint32_t> shownRowsAndColumns(const Image& img) {
    uint32_t rows = 0, cols = 0;
    for (uint32_t y = 0; y < img.height; ++y) {
        bool any = false;
        for (uint32_t x = 0; x < img.width; ++x) any = any || std::isfinite(img.depthAt(x, y));
        rows += any;
    }
    for (uint32_t x = 0; x < img.width; ++x) {
        bool any = false;
        for (uint32_t y = 0; y < img.height; ++y) any = any || std::isfinite(img.depthAt(x, y));
        cols += any;
    }
    return {rows, cols};
}

TEST(CameraScale, UnitScaleIsTheUnscaledCamera) {
    const Dims d{37, 29, 24};
    const Camera a = orbitCamera(d, 35, 30, 1.0), b = orbitCamera(d, {1, 1, 1}, 35, 30, 1.0);
    EXPECT_EQ(a.eye, b.eye);
    EXPECT_EQ(a.target, b.target);
    EXPECT_EQ(b.scale, (std::array<double, 3>{1, 1, 1}));
}

TEST(CameraScale, UniformPowerOfTwoScaleGivesTheSameImage) {
    const RenderCase& c = renderCase("strata");
    const convert::Representation& dense = renderRepresentation("strata", "dense");
    RenderSettings s = sideView(c.volume.dims(), {1, 1, 1});
    s.camera = orbitCamera(c.volume.dims(), {1, 1, 1}, 35, 30, 1.0);
    s.tf = c.tf;
    RenderSettings t = s;
    t.camera = orbitCamera(c.volume.dims(), {4, 4, 4}, 35, 30, 1.0);
    auto a = dense.render(s), b = dense.render(t);
    ASSERT_TRUE(a && b);
    const ImageDiff diff = compareImages(a->image, b->image, 0.0f, 0.0f);
    EXPECT_EQ(diff.pixels, 0u) << diff.first;
}

TEST(CameraScale, VerticalScaleMakesTheModelTaller) {
    const RenderCase& c = renderCase("strata");
    const convert::Representation& dense = renderRepresentation("strata", "dense");
    double ratio[2] = {0, 0};
    int i = 0;
    for (double z : {1.0, 3.0}) {
        RenderSettings s = sideView(c.volume.dims(), {1, 1, z});
        s.tf = c.tf;
        auto img = dense.render(s);
        ASSERT_TRUE(img) << img.status().message();
        const auto [rows, cols] = shownRowsAndColumns(img->image);
        ASSERT_GT(rows, 0u);
        ratio[i++] = double(rows) / double(cols);
    }
    EXPECT_GT(ratio[1], 2.0 * ratio[0]) << "height/width " << ratio[0] << " at z scale 1, " << ratio[1] << " at 3";
}

TEST(CameraScale, SettingsRejectABadScale) {
    RenderSettings s = sideView({8, 8, 8}, {1, 1, 1});
    for (double bad : {0.0, -1.0, double(INFINITY)}) {
        s.camera.scale = {1, bad, 1};
        const Status st = checkRenderSettings(s, {8, 8, 8});
        EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
        EXPECT_NE(st.message().find("scale"), std::string::npos) << st.message();
    }
}

// Straight down with an orthographic view one voxel per pixel: pixel (px, py) sees column
// (px, h − 1 − py) alone, and its depth is the eye's height above the column's highest
// shown voxel (a perspective camera would see the columns' sides too).
TEST(CameraOrtho, StraightDownSeesEachColumnFromAbove) {
    const RenderCase& c = renderCase("strata");
    const Dims d = c.volume.dims();
    RenderSettings s;
    s.width = d.w;
    s.height = d.h;
    s.threads = 1;
    s.tf = c.tf;
    const double eyeZ = d.d + 10.0;
    s.camera.eye = {d.w / 2.0, d.h / 2.0, eyeZ};
    s.camera.target = {d.w / 2.0, d.h / 2.0, 0.0};
    s.camera.up = {0, 1, 0};
    s.camera.orthoHeight = double(d.h);
    ASSERT_TRUE(checkRenderSettings(s, d));
    for (const char* repr : {"dense", "quadstack"}) {
        auto img = renderRepresentation("strata", repr).render(s);
        ASSERT_TRUE(img) << img.status().message();
        uint64_t hits = 0, wrong = 0;
        for (uint32_t py = 0; py < d.h; ++py)
            for (uint32_t px = 0; px < d.w; ++px) {
                const uint32_t y = d.h - 1 - py;
                float expected = INFINITY;
                for (uint32_t z = d.d; z-- > 0;)
                    if (s.tf.lookup(c.volume.at(px, y, z)).shown()) {
                        expected = float(eyeZ - (z + 1));
                        break;
                    }
                hits += std::isfinite(expected);
                const float got = img->image.depthAt(px, py);
                if (!(got == expected)) {
                    if (wrong == 0) ADD_FAILURE() << repr << ": pixel " << px << "," << py << " depth " << got << ", expected " << expected;
                    ++wrong;
                }
            }
        EXPECT_EQ(wrong, 0u) << repr;
        EXPECT_GT(hits, uint64_t(d.w) * d.h / 2) << repr;
    }
}

// orthographicCamera frames the plane through the target as the perspective camera does:
// the same eye, target and up, a view height of 2 · distance · tan(fovY / 2).
TEST(CameraOrtho, FramesTheTargetPlaneLikeThePerspectiveCamera) {
    const Camera p = orbitCamera({40, 30, 20}, 35, 30, 1.0);
    const Camera o = orthographicCamera(p);
    EXPECT_TRUE(o.orthographic());
    EXPECT_FALSE(p.orthographic());
    EXPECT_EQ(o.eye, p.eye);
    EXPECT_EQ(o.target, p.target);
    const double dist = std::hypot(p.target[0] - p.eye[0], p.target[1] - p.eye[1], p.target[2] - p.eye[2]);
    EXPECT_NEAR(o.orthoHeight, 2.0 * dist * std::tan(p.fovY * M_PI / 360.0), 1e-9 * dist);
    EXPECT_EQ(orthographicCamera(o).orthoHeight, o.orthoHeight);
}

TEST(CameraOrtho, SettingsRejectABadViewHeight) {
    RenderSettings s = sideView({8, 8, 8}, {1, 1, 1});
    for (double bad : {-1.0, double(INFINITY), double(NAN)}) {
        s.camera.orthoHeight = bad;
        const Status st = checkRenderSettings(s, {8, 8, 8});
        EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
        EXPECT_NE(st.message().find("orthoHeight"), std::string::npos) << st.message();
    }
}

}  // namespace
}  // namespace qs::test
