// A legend and a scale bar beside a rendered image, text through FreeType
// (qs/convert/overlay.h).
#include "qs/convert/overlay.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace qs::convert {

namespace {

// Decodes UTF-8 to code points; a malformed byte reads as U+FFFD.
std::vector<uint32_t> codePoints(const std::string& s) {
    std::vector<uint32_t> out;
    for (size_t i = 0; i < s.size();) {
        const auto b = static_cast<unsigned char>(s[i]);
        const int n = b < 0x80 ? 0 : (b & 0xE0) == 0xC0 ? 1 : (b & 0xF0) == 0xE0 ? 2 : (b & 0xF8) == 0xF0 ? 3 : -1;
        if (n == 0 || n < 0 || i + size_t(n) >= s.size()) {
            out.push_back(n == 0 ? b : 0xFFFD);
            i += 1;
            continue;
        }
        uint32_t cp = b & (0x3F >> n);
        bool ok = true;
        for (int k = 1; k <= n; ++k) {
            const auto c = static_cast<unsigned char>(s[i + size_t(k)]);
            ok = ok && (c & 0xC0) == 0x80;
            cp = (cp << 6) | (c & 0x3F);
        }
        out.push_back(ok ? cp : 0xFFFD);
        i += ok ? size_t(n) + 1 : 1;
    }
    return out;
}

struct FtLibrary {
    FT_Library lib = nullptr;
    FT_Face face = nullptr;
    ~FtLibrary() {
        if (face) FT_Done_Face(face);
        if (lib) FT_Done_FreeType(lib);
    }
};

// Draws into a composed premultiplied-RGBA image; every margin pixel is opaque, so
// "over" with an opaque colour of coverage c is a lerp.
class Canvas {
public:
    Canvas(Image& img, FT_Face face) : mImg(img), mFace(face) {}

    void fill(const PixelRect& r, const std::array<float, 3>& rgb) {
        for (uint32_t y = r.y; y < r.y + r.h && y < mImg.height; ++y)
            for (uint32_t x = r.x; x < r.x + r.w && x < mImg.width; ++x) blend(x, y, rgb, 1.0f);
    }

    // Width in pixels of a line of text (advances, no kerning).
    uint32_t textWidth(const std::string& s) {
        long w = 0;
        for (uint32_t cp : codePoints(s))
            if (FT_Load_Char(mFace, cp, FT_LOAD_DEFAULT) == 0) w += mFace->glyph->advance.x;
        return uint32_t((w + 63) / 64);
    }

    // Text with its baseline at y, starting at x, in black.
    void text(const std::string& s, int x, int baseline) {
        long pen = long(x) * 64;
        for (uint32_t cp : codePoints(s)) {
            if (FT_Load_Char(mFace, cp, FT_LOAD_RENDER) != 0) continue;
            const FT_GlyphSlot g = mFace->glyph;
            const FT_Bitmap& bm = g->bitmap;
            const long gx = pen / 64 + g->bitmap_left, gy = long(baseline) - g->bitmap_top;
            for (unsigned row = 0; row < bm.rows; ++row)
                for (unsigned col = 0; col < bm.width; ++col) {
                    const long px = gx + long(col), py = gy + long(row);
                    if (px < 0 || py < 0 || px >= long(mImg.width) || py >= long(mImg.height)) continue;
                    const uint8_t cov = bm.buffer[long(row) * bm.pitch + long(col)];
                    if (cov) blend(uint32_t(px), uint32_t(py), {0, 0, 0}, float(cov) / 255.0f);
                }
            pen += g->advance.x;
        }
    }

private:
    void blend(uint32_t x, uint32_t y, const std::array<float, 3>& rgb, float a) {
        float* p = mImg.rgba.data() + 4 * (size_t(y) * mImg.width + x);
        for (int c = 0; c < 3; ++c) p[c] = p[c] * (1.0f - a) + rgb[size_t(c)] * a;
        p[3] = p[3] * (1.0f - a) + a;
    }
    Image& mImg;
    FT_Face mFace;
};

}  // namespace

std::string overlayFontFile() { return QS_FONT_FILE; }

Expected<Image> drawOverlay(const Image& image, const OverlaySpec& spec, OverlayReport* report) {
    if (image.width == 0 || image.height == 0) return Status(ErrorCode::kInvalidArgument, "overlay: empty image");
    if (spec.fontPixels < 6 || spec.fontPixels > 128)
        return Status(ErrorCode::kInvalidArgument,
                      "overlay: font size " + std::to_string(spec.fontPixels) + " is not within 6..128 pixels");
    if (spec.scaleBar && !(spec.scaleBar->pixels >= 1 && spec.scaleBar->pixels <= double(kMaxImageSide)))
        return Status(ErrorCode::kInvalidArgument, "overlay: a scale bar of " + std::to_string(spec.scaleBar->pixels) +
                                                       " pixels is not within 1.." + std::to_string(kMaxImageSide));
    FtLibrary ft;
    if (FT_Init_FreeType(&ft.lib) != 0) return Status(ErrorCode::kIoError, "overlay: FreeType does not initialise");
    if (FT_New_Face(ft.lib, QS_FONT_FILE, 0, &ft.face) != 0)
        return Status(ErrorCode::kIoError, std::string("overlay: cannot open the font '") + QS_FONT_FILE +
                                               "' (Debian package fonts-dejavu-core)");
    if (FT_Set_Pixel_Sizes(ft.face, 0, spec.fontPixels) != 0)
        return Status(ErrorCode::kInvalidArgument, "overlay: the font has no size " + std::to_string(spec.fontPixels));

    const uint32_t em = spec.fontPixels, pad = em, row = em * 3 / 2, swatch = em;
    const uint32_t ascent = uint32_t(std::lround(double(ft.face->size->metrics.ascender) / 64.0));
    // The margins' sizes, measured with the font before anything is drawn.
    Image probe;
    probe.width = probe.height = 1;
    probe.rgba.assign(4, 0.0f);
    Canvas measure(probe, ft.face);
    uint32_t legendW = 0;
    if (!spec.legend.empty()) {
        uint32_t names = 0;
        for (const LegendEntry& e : spec.legend) names = std::max(names, measure.textWidth(e.name));
        legendW = pad + swatch + em / 2 + names + pad;
    }
    uint32_t barH = 0, barW = 0;
    if (spec.scaleBar) {
        barW = uint32_t(std::lround(spec.scaleBar->pixels));
        const uint32_t lines = spec.scaleBar->note.empty() ? 1 : 2;
        barH = pad + em / 2 + em / 2 + lines * row + pad / 2;
        const uint32_t need = pad + std::max({barW, measure.textWidth(spec.scaleBar->label),
                                              measure.textWidth(spec.scaleBar->note)}) + pad;
        if (need > image.width + legendW) legendW += need - (image.width + legendW);
    }
    const uint64_t legendRows = pad + uint64_t(row) * spec.legend.size() + pad;
    const uint64_t outW = uint64_t(image.width) + legendW;
    const uint64_t outH = std::max<uint64_t>(image.height, spec.legend.empty() ? 0 : legendRows) + barH;
    if (outW > kMaxImageSide || outH > kMaxImageSide)
        return Status(ErrorCode::kInvalidArgument, "overlay: the image with its margins would be " +
                                                       std::to_string(outW) + "x" + std::to_string(outH) +
                                                       " pixels, over " + std::to_string(kMaxImageSide) + " a side");

    Image out;
    out.width = uint32_t(outW);
    out.height = uint32_t(outH);
    out.rgba.assign(size_t(outW) * outH * 4, 1.0f);  // opaque white margins
    out.depth.assign(size_t(outW) * outH, std::numeric_limits<float>::infinity());
    for (uint32_t y = 0; y < image.height; ++y) {
        std::copy_n(image.rgba.data() + size_t(y) * image.width * 4, size_t(image.width) * 4,
                    out.rgba.data() + size_t(y) * out.width * 4);
        std::copy_n(image.depth.data() + size_t(y) * image.width, image.width, out.depth.data() + size_t(y) * out.width);
    }
    Canvas canvas(out, ft.face);
    OverlayReport rep;
    for (size_t i = 0; i < spec.legend.size(); ++i) {
        const uint32_t x = image.width + pad, y = pad + uint32_t(i) * row;
        canvas.fill({x, y, swatch, swatch}, {0, 0, 0});
        const PixelRect inner{x + 1, y + 1, swatch - 2, swatch - 2};
        canvas.fill(inner, spec.legend[i].rgb);
        rep.swatches.push_back(inner);
        canvas.text(spec.legend[i].name, int(x + swatch + em / 2), int(y + (swatch + ascent) / 2 - 1));
    }
    if (spec.scaleBar) {
        const uint32_t top = out.height - barH + pad, x = pad, thick = std::max(2u, em / 4);
        const PixelRect bar{x, top + em / 2 - thick, barW, thick};
        canvas.fill(bar, {0, 0, 0});
        for (uint32_t tx : {x, x + barW - 1}) canvas.fill({tx, top, 1, em / 2}, {0, 0, 0});  // end ticks
        rep.bar = bar;
        uint32_t baseline = top + em / 2 + ascent + em / 4;
        canvas.text(spec.scaleBar->label, int(x), int(baseline));
        if (!spec.scaleBar->note.empty()) canvas.text(spec.scaleBar->note, int(x), int(baseline + row));
    }
    if (report) *report = std::move(rep);
    return out;
}

}  // namespace qs::convert
