// The legend and scale bar drawn beside a rendered image (qs/convert/overlay.h): the
// rendered pixels are kept, each swatch has its unit's colour, the bar is as long as asked
// (rounded to whole pixels), FreeType drew the text, bad specs are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "qs/convert/overlay.h"

namespace qs::convert {
namespace {

Image pattern(uint32_t w, uint32_t h) {
    Image img;
    img.width = w;
    img.height = h;
    img.rgba.resize(size_t(w) * h * 4);
    img.depth.resize(size_t(w) * h);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        for (int c = 0; c < 4; ++c) img.rgba[4 * i + size_t(c)] = float((i * 7 + size_t(c) * 13) % 17) / 16.0f;
        img.depth[i] = i % 3 ? float(i) : INFINITY;
    }
    return img;
}

bool isBlack(const Image& img, uint32_t x, uint32_t y) {
    const float* p = img.pixel(x, y);
    return p[0] == 0 && p[1] == 0 && p[2] == 0 && p[3] == 1;
}

TEST(Overlay, LegendAndScaleBarBesideTheImage) {
    const Image img = pattern(64, 48);
    OverlaySpec spec;
    spec.legend = {{3, "Clay", {0.8f, 0.2f, 0.1f}}, {5, "Sand", {0.9f, 0.85f, 0.3f}}, {9, "Peat (Holland)", {0.3f, 0.2f, 0.1f}}};
    spec.scaleBar = ScaleBarSpec{40.4, "500 m", "at the target's depth"};
    OverlayReport rep;
    auto out = drawOverlay(img, spec, &rep);
    ASSERT_TRUE(out) << out.status().message();
    ASSERT_GT(out->width, img.width);
    ASSERT_GT(out->height, img.height);
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            for (int c = 0; c < 4; ++c) ASSERT_EQ(out->pixel(x, y)[c], img.pixel(x, y)[c]) << x << "," << y;
            ASSERT_EQ(out->depthAt(x, y) == img.depthAt(x, y) || (std::isinf(out->depthAt(x, y)) && std::isinf(img.depthAt(x, y))), true);
        }
    ASSERT_EQ(rep.swatches.size(), 3u);
    for (size_t i = 0; i < 3; ++i) {
        const PixelRect& r = rep.swatches[i];
        EXPECT_GE(r.x, img.width);  // in the margin
        for (uint32_t y = r.y; y < r.y + r.h; ++y)
            for (uint32_t x = r.x; x < r.x + r.w; ++x)
                for (int c = 0; c < 3; ++c) ASSERT_EQ(out->pixel(x, y)[c], spec.legend[i].rgb[size_t(c)]);
        // The name beside the swatch: FreeType drew dark pixels there.
        uint32_t dark = 0;
        for (uint32_t y = r.y; y < r.y + r.h; ++y)
            for (uint32_t x = r.x + r.w + 2; x < out->width; ++x) dark += out->pixel(x, y)[0] < 0.5f;
        EXPECT_GT(dark, 5u) << spec.legend[i].name;
    }
    ASSERT_TRUE(rep.bar);
    EXPECT_EQ(rep.bar->w, 40u);
    EXPECT_GE(rep.bar->y, img.height);  // below the image
    const uint32_t y = rep.bar->y + rep.bar->h / 2;
    uint32_t run = 0;
    for (uint32_t x = rep.bar->x; x < out->width && isBlack(*out, x, y); ++x) ++run;
    EXPECT_EQ(run, 40u);
    EXPECT_FALSE(isBlack(*out, rep.bar->x - 1, y));
}

TEST(Overlay, RefusesBadSpecs) {
    const Image img = pattern(8, 8);
    OverlaySpec spec;
    spec.fontPixels = 2;
    EXPECT_EQ(drawOverlay(img, spec).status().code(), ErrorCode::kInvalidArgument);
    spec.fontPixels = 14;
    spec.scaleBar = ScaleBarSpec{0.0, "0 m", ""};
    EXPECT_EQ(drawOverlay(img, spec).status().code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(drawOverlay(Image{}, OverlaySpec{}).status().code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace qs::convert
