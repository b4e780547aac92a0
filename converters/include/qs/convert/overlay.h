// QuadStack converters — a legend and a scale bar drawn beside a rendered image (feature
// TEXT: FreeType and the DejaVu Sans font; qs render --legend, --scale-bar).
//
// The rendered image is kept as it is, pixel for pixel, at the top left of a larger
// image; the legend takes a margin on its right, the scale bar a margin below it, both
// opaque white with black text, so nothing is drawn over the model. Text is rasterised
// by FreeType (anti-aliased, 8-bit coverage) from the font file the build found.
//
// Legend: one row per entry, top-down in the order given: a swatch of the entry's colour
// (opaque, with a black outline) and its name. Scale bar: a black bar of `pixels` pixels
// (rounded to whole pixels), ends marked by ticks, its label (e.g. "500 m") and an
// optional note under it (e.g. "at the target's depth").
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "qs/render.h"
#include "qs/status.h"

namespace qs::convert {

struct LegendEntry {
    uint32_t value = 0;
    std::string name;                   // UTF-8; shown beside the swatch
    std::array<float, 3> rgb{1, 1, 1};  // swatch colour, 0..1
};

struct ScaleBarSpec {
    double pixels = 0;   // bar length on the image (pixels, > 0)
    std::string label;   // e.g. "500 m"
    std::string note;    // a second line, may be empty
};

struct OverlaySpec {
    std::vector<LegendEntry> legend;      // empty: no legend margin
    std::optional<ScaleBarSpec> scaleBar;  // none: no scale-bar margin
    uint32_t fontPixels = 14;             // text height (pixels per em)
};

// A rectangle of the composed image (pixels; row 0 is the top row).
struct PixelRect {
    uint32_t x = 0, y = 0, w = 0, h = 0;
};

// What drawOverlay drew, where.
struct OverlayReport {
    std::vector<PixelRect> swatches;  // one per legend entry, in order (the fill, inside the outline)
    std::optional<PixelRect> bar;     // the bar's fill (w = the rounded length)
};

// The font the build found (QS_FONT_FILE), for messages.
std::string overlayFontFile();

// `image` with the margins of `spec` around it (depth +infinity there). kInvalidArgument
// for an empty image, a bar of no or over 16384 pixels, a font size outside 6..128;
// kIoError when the font cannot be opened (naming the file).
Expected<Image> drawOverlay(const Image& image, const OverlaySpec& spec, OverlayReport* report = nullptr);

}  // namespace qs::convert
