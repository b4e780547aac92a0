// libFuzzer target for rendering and surface extraction on files the reader accepts
// (format-spec/quadstack-format.md §11.4: the load checks make every query memory-safe,
// and the ray caster and the surface walk are queries). Any input is rejected by the
// reader, or renders (both modes, a view and clip box chosen by the input's last bytes)
// and gives the unit extents and layer surfaces of its first attribute values without a
// crash, a sanitizer report or a hang; a surface is NaN exactly where its extent is absent.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_common.h"
#include "qs/qs.h"

namespace {

// Small images and planes, so that the fuzzer runs hundreds of inputs a second.
constexpr uint64_t kMaxColumns = 1u << 12;
constexpr uint32_t kMaxDepth = 1u << 12;

// A few knobs from the input's last bytes (they are also part of the file, so a mutation
// changes both, which is fine for a fuzzer).
struct Knobs {
    uint8_t b[4] = {0, 0, 0, 0};
    Knobs(const uint8_t* data, size_t size) {
        for (size_t i = 0; i < 4 && i < size; ++i) b[i] = data[size - 1 - i];
    }
};

void render(const qs::QuadStack& q, const Knobs& k) {
    const qs::Dims& d = q.dims();
    qs::RenderSettings rs;
    rs.width = 8 + k.b[0] % 9;
    rs.height = 6 + k.b[1] % 7;
    rs.threads = 1;
    rs.tf = qs::TransferFunction::fromAttributes(q.attributes(), q.nodata());
    if (k.b[2] & 1) rs.tf.hide(q.sections().palette.empty() ? 0 : q.sections().palette[0]);
    auto cam = qs::standardView(d, k.b[2] % qs::kStandardViewCount);
    if (!cam) __builtin_trap();  // every standard view exists for every volume
    rs.camera = *cam;
    if (k.b[3] & 1) {
        // A clip box inside the volume, from the knobs.
        qs::Box c{0, 0, 0, d.w, d.h, d.d};
        c.x0 = k.b[3] % d.w;
        c.z1 = d.d - (k.b[0] % d.d);
        if (c.z1 <= c.z0) c.z1 = c.z0 + 1;
        rs.clip = c;
    }
    for (qs::RenderMode mode : {qs::RenderMode::kSurface, qs::RenderMode::kComposite}) {
        rs.mode = mode;
        auto image = qs::renderQuadStack(q, rs);
        if (!image) continue;  // a MIPS section that does not validate is refused, not a crash
        if (image->rgba.size() != size_t(rs.width) * rs.height * 4) __builtin_trap();
        for (float v : image->rgba)
            if (!(v >= 0.0f && v <= 1.0001f)) __builtin_trap();  // premultiplied, in [0, 1]
    }
}

void surfaces(const qs::QuadStack& q) {
    const auto& palette = q.sections().palette;
    for (size_t i = 0; i < palette.size() && i < 3; ++i) {
        for (qs::Occurrence occ : {qs::Occurrence::kEnvelope, qs::Occurrence::kUppermost, qs::Occurrence::kLowermost}) {
            auto extent = qs::unitExtent(q, palette[i], occ);
            if (!extent) continue;
            if (extent->width != q.dims().w || extent->height != q.dims().h) __builtin_trap();
            for (qs::SurfaceSide side : {qs::SurfaceSide::kTop, qs::SurfaceSide::kBottom}) {
                auto grid = qs::surfaceGrid(*extent, side, q.georef() ? &*q.georef() : nullptr);
                if (!grid) continue;
                for (uint32_t y = 0; y < grid->height; ++y)
                    for (uint32_t x = 0; x < grid->width; ++x)
                        if (grid->present(x, y) != extent->present(x, y)) __builtin_trap();
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    qs::ReadOptions ro;
    ro.verifyChecksums = false;
    ro.maxColumns = kMaxColumns;
    ro.maxDepth = kMaxDepth;
    auto q = qs::readMemory(std::span<const uint8_t>(data, size), ro);
    if (!q) return 0;
    const Knobs k(data, size);
    render(*q, k);
    surfaces(*q);
    return 0;
}
