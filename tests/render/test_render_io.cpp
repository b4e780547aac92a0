// Images out and transfer functions in: PNG read back with libpng equals the image's
// bytes, OpenEXR read back with OpenEXR has R, G, B, A (half) and Z (float) with the
// image's values; the transfer function JSON and the --hide / --opacity lists.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <gtest/gtest.h>
#include <png.h>

#include <Imath/half.h>
#include <filesystem>

#include "qs/convert/render_io.h"
#include "render_fixtures.h"

namespace qs::test {
namespace {

std::string tempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("qs_render_io_" + std::to_string(::getpid()) + "_" + name)).string();
}

// A rendered image with hits, misses, partial alpha and a background.
Image sampleImage(RenderMode mode) {
    const RenderCase& c = renderCase("strata");
    RenderSettings s = renderVariants(c, 37, 23).front().settings;
    s.mode = mode;
    s.background = {0.25f, 0.5f, 0.75f, 0.5f};
    return renderRepresentation("strata", "quadstack").render(s).value().image;
}

TEST(RenderIo, PngReadBackWithLibpngEqualsTheImage) {
    for (RenderMode mode : {RenderMode::kSurface, RenderMode::kComposite}) {
        const Image img = sampleImage(mode);
        const std::string path = tempPath("image.png");
        ASSERT_TRUE(convert::writePng(path, img));
        png_image png;
        std::memset(&png, 0, sizeof png);
        png.version = PNG_IMAGE_VERSION;
        ASSERT_TRUE(png_image_begin_read_from_file(&png, path.c_str())) << png.message;
        png.format = PNG_FORMAT_RGBA;
        std::vector<uint8_t> bytes(PNG_IMAGE_SIZE(png));
        ASSERT_TRUE(png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr)) << png.message;
        ASSERT_EQ(png.width, img.width);
        ASSERT_EQ(png.height, img.height);
        uint64_t partial = 0;
        for (uint32_t y = 0; y < img.height; ++y)
            for (uint32_t x = 0; x < img.width; ++x) {
                for (int ch = 0; ch < 4; ++ch)
                    ASSERT_EQ(bytes[(size_t(y) * img.width + x) * 4 + ch], convert::pngByte(img, x, y, ch))
                        << "pixel " << x << "," << y << " channel " << ch;
                const float* p = img.pixel(x, y);
                // Straight alpha: a fully covered pixel stores its colour as is.
                if (p[3] == 1.0f) {
                    EXPECT_EQ(bytes[(size_t(y) * img.width + x) * 4], std::lround(std::clamp(p[0], 0.f, 1.f) * 255));
                }
                partial += p[3] > 0.0f && p[3] < 1.0f;
            }
        EXPECT_GT(partial, 0u);  // the half-transparent background at least
        std::filesystem::remove(path);
    }
}

TEST(RenderIo, ExrReadBackWithOpenExrHasRgbaHalfAndFloatDepth) {
    const Image img = sampleImage(RenderMode::kSurface);
    const std::string path = tempPath("image.exr");
    ASSERT_TRUE(convert::writeExr(path, img));
    Imf::InputFile file(path.c_str());
    const Imf::ChannelList& ch = file.header().channels();
    std::vector<std::string> names;
    for (auto it = ch.begin(); it != ch.end(); ++it) names.push_back(it.name());
    EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "G", "R", "Z"}));  // OpenEXR sorts channel names
    for (const char* n : {"R", "G", "B", "A"}) EXPECT_EQ(ch.findChannel(n)->type, Imf::HALF) << n;
    EXPECT_EQ(ch.findChannel("Z")->type, Imf::FLOAT);
    const Imath::Box2i dw = file.header().dataWindow();
    ASSERT_EQ(uint32_t(dw.max.x - dw.min.x + 1), img.width);
    ASSERT_EQ(uint32_t(dw.max.y - dw.min.y + 1), img.height);
    const size_t n = size_t(img.width) * img.height;
    std::vector<Imath::half> rgba[4];
    std::vector<float> z(n);
    Imf::FrameBuffer fb;
    static const char* kNames[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c) {
        rgba[c].resize(n);
        fb.insert(kNames[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(rgba[c].data()), sizeof(Imath::half),
                                        sizeof(Imath::half) * img.width));
    }
    fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(z.data()), sizeof(float), sizeof(float) * img.width));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    uint64_t hits = 0, misses = 0;
    for (size_t i = 0; i < n; ++i) {
        for (int c = 0; c < 4; ++c) EXPECT_EQ(float(rgba[c][i]), float(Imath::half(img.rgba[4 * i + c]))) << i;
        if (std::isinf(img.depth[i])) {
            EXPECT_TRUE(std::isinf(z[i]) && z[i] > 0);
            ++misses;
        } else {
            EXPECT_EQ(z[i], img.depth[i]);
            ++hits;
        }
    }
    EXPECT_GT(hits, 0u);
    EXPECT_GT(misses, 0u);
    std::filesystem::remove(path);
}

TEST(RenderIo, WriteImageByExtension) {
    const Image img = sampleImage(RenderMode::kSurface);
    EXPECT_EQ(convert::writeImage(tempPath("x.tif"), img).code(), ErrorCode::kInvalidArgument);
    EXPECT_EQ(convert::writePng(tempPath("empty.png"), Image{}).code(), ErrorCode::kInvalidArgument);
}

TEST(TransferFunctionJson, AppliesFieldsOverTheDefaults) {
    TransferFunction tf = TransferFunction::fromAttributes(gen::familyInfo("strata").value().attributes, 0);
    const TfEntry before = tf.lookup(3);
    std::array<float, 4> bg{0, 0, 0, 0};
    ASSERT_TRUE(convert::applyTransferFunctionJson(
        R"({"background": [0.1, 0.2, 0.3, 1], "attributes": [
             {"value": 3, "opacity": 0.5},
             {"value": 4, "color": "#ff8000", "visible": false},
             {"value": 0, "visible": true, "opacity": 0.01, "color": [0, 0.5, 1]}]})",
        "tf", tf, bg));
    EXPECT_EQ(bg, (std::array<float, 4>{0.1f, 0.2f, 0.3f, 1.0f}));
    EXPECT_EQ(tf.lookup(3).rgb, before.rgb);
    EXPECT_EQ(tf.lookup(3).opacity, 0.5f);
    EXPECT_TRUE(tf.lookup(3).visible);
    EXPECT_EQ(tf.lookup(4).rgb, (std::array<float, 3>{1.0f, 128.0f / 255.0f, 0.0f}));
    EXPECT_FALSE(tf.lookup(4).shown());
    EXPECT_TRUE(tf.lookup(0).shown());  // nodata shown when named
}

TEST(TransferFunctionJson, RejectsBadDocumentsWithTheField) {
    const TransferFunction base = TransferFunction::fromAttributes({}, std::nullopt);
    const std::pair<const char*, const char*> cases[] = {
        {"{", "not valid JSON"},
        {"[]", "must be a JSON object"},
        {R"({"colours": []})", "unknown field 'colours'"},
        {R"({"background": [1, 1, 1]})", "background"},
        {R"({"attributes": {}})", "attributes"},
        {R"({"attributes": [{"opacity": 0.5}]})", "attributes[0].value"},
        {R"({"attributes": [{"value": 1, "opacity": 2}]})", "attributes[0].opacity"},
        {R"({"attributes": [{"value": 1}, {"value": 2, "color": [1, 2, 3]}]})", "attributes[1].color"},
        {R"({"attributes": [{"value": 1, "color": "#12345g"}]})", "attributes[0].color"},
        {R"({"attributes": [{"value": 1, "visible": 1}]})", "attributes[0].visible"},
        {R"({"attributes": [{"value": 1, "shade": 1}]})", "unknown field 'shade'"},
    };
    for (const auto& [doc, expect] : cases) {
        TransferFunction tf = base;
        std::array<float, 4> bg{0, 0, 0, 0};
        const Status s = convert::applyTransferFunctionJson(doc, "tf.json", tf, bg);
        EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << doc;
        EXPECT_NE(s.message().find(expect), std::string::npos) << doc << " -> " << s.message();
        EXPECT_EQ(s.message().find('\n'), std::string::npos);
        EXPECT_EQ(tf, base) << "a failed document must leave the transfer function alone";
    }
}

TEST(TransferFunctionLists, HideAndOpacity) {
    TransferFunction tf = TransferFunction::fromAttributes({}, std::nullopt);
    ASSERT_TRUE(convert::applyHideList("3,5", tf));
    EXPECT_FALSE(tf.lookup(3).shown());
    EXPECT_FALSE(tf.lookup(5).shown());
    EXPECT_TRUE(tf.lookup(4).shown());
    ASSERT_TRUE(convert::applyOpacityList("7=0.2,8=1", tf));
    EXPECT_EQ(tf.lookup(7).opacity, 0.2f);
    EXPECT_EQ(tf.lookup(8).opacity, 1.0f);
    for (const char* bad : {"", "3,", "x", "3;5", "-1"}) EXPECT_FALSE(convert::applyHideList(bad, tf)) << bad;
    for (const char* bad : {"7", "7=", "7=1.5", "=0.2", "7=0.2,", "7=abc"}) EXPECT_FALSE(convert::applyOpacityList(bad, tf)) << bad;
}

TEST(TransferFunctionLists, UnitNamesFromTheAttributeTable) {
    AttributeTable units;
    units.set({3, "Clay", {200, 100, 50, 255}, {}});
    units.set({5, "Fine sand", {250, 220, 120, 255}, {}});
    TransferFunction tf = TransferFunction::fromAttributes(units, std::nullopt);
    ASSERT_TRUE(convert::applyHideList("clay,4", tf, &units));  // names in any case, values still work
    EXPECT_FALSE(tf.lookup(3).shown());
    EXPECT_FALSE(tf.lookup(4).shown());
    EXPECT_TRUE(tf.lookup(5).shown());
    ASSERT_TRUE(convert::applyOpacityList("Fine sand=0.25", tf, &units));
    EXPECT_EQ(tf.lookup(5).opacity, 0.25f);
    std::array<float, 4> bg{0, 0, 0, 0};
    ASSERT_TRUE(convert::applyTransferFunctionJson(R"({"attributes": [{"name": "Fine sand", "visible": false}]})", "tf",
                                                   tf, bg, &units));
    EXPECT_FALSE(tf.lookup(5).shown());
    const Status s = convert::applyHideList("Peat", tf, &units);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(s.message().find("units: Clay (3), Fine sand (5)"), std::string::npos) << s.message();
    const Status j = convert::applyTransferFunctionJson(R"({"attributes": [{"name": "Peat"}]})", "tf", tf, bg, &units);
    EXPECT_NE(j.message().find("attributes[0].name: no unit named 'Peat'"), std::string::npos) << j.message();
    EXPECT_FALSE(convert::applyHideList("Clay", tf));  // without the table, names are unknown
}

}  // namespace
}  // namespace qs::test
