// Rendered images as PNG (libpng's simplified API, to memory, then an atomic write) and
// as OpenEXR (RGBA half + Z float), the formats of qs/convert/render_io.h.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>

#include <Imath/half.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "qs/convert/atomic_file.h"
#include "qs/convert/render_io.h"
#include "qs/io.h"

namespace qs::convert {

namespace {

Status checkImage(const Image& image) {
    if (image.width == 0 || image.height == 0 || image.rgba.size() != size_t(image.width) * image.height * 4 ||
        image.depth.size() != size_t(image.width) * image.height)
        return {ErrorCode::kInvalidArgument, "the image is empty or its buffers do not match its size"};
    return Status::ok();
}

uint8_t toByte(float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

}  // namespace

uint8_t pngByte(const Image& image, uint32_t x, uint32_t y, int c) {
    const float* p = image.pixel(x, y);
    if (c == 3) return toByte(p[3]);
    return p[3] > 0.0f ? toByte(p[c] / p[3]) : 0;
}

Expected<std::vector<uint8_t>> encodePng(const Image& image) {
    QS_RETURN_IF_ERROR(checkImage(image));
    std::vector<uint8_t> pixels(size_t(image.width) * image.height * 4);
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x)
            for (int c = 0; c < 4; ++c) pixels[(size_t(y) * image.width + x) * 4 + c] = pngByte(image, x, y, c);
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = image.width;
    png.height = image.height;
    png.format = PNG_FORMAT_RGBA;
    png_alloc_size_t size = 0;
    if (!png_image_write_get_memory_size(png, size, 0, pixels.data(), 0, nullptr))
        return Status(ErrorCode::kUnsupported, std::string("libpng cannot encode the image: ") + png.message);
    std::vector<uint8_t> out(size);
    if (!png_image_write_to_memory(&png, out.data(), &size, 0, pixels.data(), 0, nullptr))
        return Status(ErrorCode::kUnsupported, std::string("libpng cannot encode the image: ") + png.message);
    out.resize(size);
    return out;
}

Status writePng(const std::string& path, const Image& image) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, encodePng(image));
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

Status writeExr(const std::string& path, const Image& image) {
    QS_RETURN_IF_ERROR(checkImage(image));
    const size_t n = size_t(image.width) * image.height;
    std::vector<Imath::half> channels[4];
    for (int c = 0; c < 4; ++c) {
        channels[c].resize(n);
        for (size_t i = 0; i < n; ++i) channels[c][i] = Imath::half(image.rgba[4 * i + c]);
    }
    QS_ASSIGN_OR_RETURN(AtomicOutput out, AtomicOutput::create(path));
    try {
        Imf::Header header(int(image.width), int(image.height));
        static const char* kNames[4] = {"R", "G", "B", "A"};
        for (const char* name : kNames) header.channels().insert(name, Imf::Channel(Imf::HALF));
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        header.compression() = Imf::ZIP_COMPRESSION;
        Imf::OutputFile file(out.path().c_str(), header);
        Imf::FrameBuffer fb;
        for (int c = 0; c < 4; ++c)
            fb.insert(kNames[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(channels[c].data()), sizeof(Imath::half),
                                            sizeof(Imath::half) * image.width));
        fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(image.depth.data())),
                                  sizeof(float), sizeof(float) * image.width));
        file.setFrameBuffer(fb);
        file.writePixels(int(image.height));
    } catch (const std::exception& e) {
        return {ErrorCode::kIoError, "OpenEXR cannot write '" + path + "': " + e.what()};
    }
    return out.commit();
}

Status writeImage(const std::string& path, const Image& image) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".png") return writePng(path, image);
    if (ext == ".exr") return writeExr(path, image);
    return {ErrorCode::kInvalidArgument,
            "unsupported image format '" + ext + "' for '" + path + "' (expected .png or .exr)"};
}

}  // namespace qs::convert
