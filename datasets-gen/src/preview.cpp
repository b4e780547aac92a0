// QuadStack datasets — PNG previews: a vertical and a horizontal slice side by side.
#include <png.h>

#include <array>
#include <cstring>
#include <map>

#include "model.h"
#include "qs/io.h"

namespace qs::gen {

namespace {

using Rgb = std::array<uint8_t, 3>;

constexpr Rgb kBackground{32, 32, 36};
constexpr Rgb kMarker{255, 255, 255};
constexpr uint32_t kMarkerWidth = 3, kGap = 6;

Rgb colourOf(const AttributeTable& table, uint32_t value) {
    const AttributeInfo* a = table.find(value);
    const std::array<uint8_t, 4> c = a ? a->rgba : defaultAttributeColour(value);
    return {c[0], c[1], c[2]};
}

// PNG bytes of an RGB image (rows top-down), palette-coded when it has at most 256
// colours (smaller files for the label volumes).
Expected<std::vector<uint8_t>> encodePng(uint32_t width, uint32_t height, const std::vector<Rgb>& pixels) {
    std::map<Rgb, uint8_t> palette;
    bool indexed = true;
    for (const Rgb& p : pixels) {
        if (palette.count(p)) continue;
        if (palette.size() == 256) {
            indexed = false;
            break;
        }
        palette.emplace(p, uint8_t(palette.size()));
    }
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = width;
    image.height = height;
    std::vector<uint8_t> buffer, colormap;
    if (indexed) {
        image.format = PNG_FORMAT_RGB_COLORMAP;
        image.colormap_entries = uint32_t(palette.size());
        colormap.resize(palette.size() * 3);
        for (const auto& [rgb, index] : palette) std::memcpy(&colormap[size_t(index) * 3], rgb.data(), 3);
        buffer.reserve(pixels.size());
        for (const Rgb& p : pixels) buffer.push_back(palette[p]);
    } else {
        image.format = PNG_FORMAT_RGB;
        buffer.resize(pixels.size() * 3);
        std::memcpy(buffer.data(), pixels.data(), buffer.size());
    }
    png_alloc_size_t size = 0;
    const void* cmap = indexed ? colormap.data() : nullptr;
    if (!png_image_write_get_memory_size(image, size, 0, buffer.data(), 0, cmap))
        return Status(ErrorCode::kUnsupported, std::string("libpng cannot encode the preview: ") + image.message);
    std::vector<uint8_t> out(size);
    if (!png_image_write_to_memory(&image, out.data(), &size, 0, buffer.data(), 0, cmap))
        return Status(ErrorCode::kUnsupported, std::string("libpng cannot encode the preview: ") + image.message);
    out.resize(size);
    return out;
}

}  // namespace

Status writePreview(const GenParams& params, const std::string& pngPath) {
    QS_ASSIGN_OR_RETURN(FamilyInfo info, familyInfo(params.family));
    QS_ASSIGN_OR_RETURN(Dims d, resolveDims(params));
    const uint32_t ys = d.h / 2;
    const uint32_t zs = std::min(d.d - 1, uint32_t(info.previewZ * d.d));
    QS_ASSIGN_OR_RETURN(Volume xz, generateBox(params, Box{0, ys, 0, d.w, ys + 1, d.d}));
    QS_ASSIGN_OR_RETURN(Volume xy, generateBox(params, Box{0, 0, zs, d.w, d.h, zs + 1}));

    // | marker | xz slice (z up) | gap | marker | xy slice (y up) |
    const uint64_t width = 2 * (uint64_t(kMarkerWidth) + d.w) + kGap, height = std::max(d.d, d.h);
    if (width > 0x7FFFFFFF / 3 || width * height > (uint64_t(1) << 31))
        return Status(ErrorCode::kLimitExceeded, "preview of " + std::to_string(width) + "x" + std::to_string(height) +
                                                     " pixels is too large");
    std::vector<Rgb> img(size_t(width * height), kBackground);
    auto put = [&](uint64_t col, uint64_t rowFromBottom, Rgb c) { img[size_t((height - 1 - rowFromBottom) * width + col)] = c; };
    const uint64_t left2 = kMarkerWidth + d.w + kGap + kMarkerWidth;
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t x = 0; x < d.w; ++x) put(kMarkerWidth + x, z, colourOf(info.attributes, xz.at(x, 0, z)));
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) put(left2 + x, y, colourOf(info.attributes, xy.at(x, y, 0)));
    // Where each slice cuts the other.
    for (uint32_t k = 0; k < kMarkerWidth; ++k) {
        put(k, zs, kMarker);
        put(left2 - kMarkerWidth + k, ys, kMarker);
    }
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> png, encodePng(uint32_t(width), uint32_t(height), img));
    return writeFileAtomic(pngPath, png).withContext("writing preview '" + pngPath + "': ");
}

}  // namespace qs::gen
