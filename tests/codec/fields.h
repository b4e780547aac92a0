// Seeded heightfields of the kinds the codecs must handle, for the codec tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace qs::test {

enum class FieldKind { kConstant, kSmooth, kSteep, kSteps, kNoise, kFull16, kFull32 };

inline const char* fieldName(FieldKind k) {
    switch (k) {
        case FieldKind::kConstant: return "constant";
        case FieldKind::kSmooth: return "smooth";
        case FieldKind::kSteep: return "steep";
        case FieldKind::kSteps: return "steps";
        case FieldKind::kNoise: return "noise";
        case FieldKind::kFull16: return "full16";
        case FieldKind::kFull32: return "full32";
    }
    return "?";
}

inline std::vector<uint32_t> makeField(FieldKind kind, uint32_t w, uint32_t h, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<uint32_t> f(size_t(w) * h);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            uint32_t v = 0;
            switch (kind) {
                case FieldKind::kConstant: v = 77; break;
                case FieldKind::kSmooth:
                    v = uint32_t(500 + 20 * std::sin(0.13 * x) + 15 * std::cos(0.11 * y) + x / 3);
                    break;
                case FieldKind::kSteep: v = 1000 * x + 377 * y + uint32_t(rng() % 3); break;
                case FieldKind::kSteps: v = (x / 5) * 40 + (y / 7) * 13; break;
                case FieldKind::kNoise: v = uint32_t(rng() % 1024); break;
                case FieldKind::kFull16: v = uint32_t(rng() % 65536); break;
                case FieldKind::kFull32: v = uint32_t(rng()); break;
            }
            f[size_t(y) * w + x] = v;
        }
    // The extremes of the full ranges occur.
    if (kind == FieldKind::kFull16) {
        f[0] = 0;
        f.back() = 65535;
    }
    if (kind == FieldKind::kFull32) {
        f[0] = 0xFFFFFFFFu;
        f.back() = 0;
    }
    return f;
}

}  // namespace qs::test
