// Test volumes: seeded random layered volumes with the features the core must
// handle (pinch-outs, repeated materials, vertical fault offsets, air on top).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "qs/render.h"
#include "qs/volume.h"

namespace qs::test {

struct LayeredParams {
    Dims dims{32, 32, 32};
    AttrType type = AttrType::kU8;
    uint32_t layers = 6;
    uint32_t materials = 5;     // values drawn from [1, materials]; repeats allowed
    bool pinchOuts = true;
    bool fault = true;
    bool air = true;            // value 0 above a wavy surface
    uint64_t seed = 1;
};

inline Volume makeLayered(const LayeredParams& p) {
    std::mt19937_64 rng(p.seed);
    Volume v = Volume::create({p.dims, p.type, std::nullopt}).value();
    const Dims d = p.dims;
    std::uniform_real_distribution<double> U(0.0, 1.0);
    struct Layer {
        uint32_t value;
        double thickness, ax, ay, fx, fy, phase;
    };
    std::vector<Layer> layers;
    for (uint32_t i = 0; i < p.layers; ++i) {
        Layer l;
        l.value = 1 + uint32_t(rng() % p.materials);
        if (p.type == AttrType::kU16) l.value *= 1000;
        if (p.type == AttrType::kU32) l.value = l.value * 100000000u + 7;
        l.thickness = double(d.d) / (p.layers + 1) * (0.5 + U(rng));
        l.ax = U(rng) * 3.0, l.ay = U(rng) * 3.0;
        l.fx = 0.05 + U(rng) * 0.3, l.fy = 0.05 + U(rng) * 0.3;
        l.phase = U(rng) * 6.28;
        layers.push_back(l);
    }
    const double faultX = d.w * (0.3 + 0.4 * U(rng));
    const double throwZ = double(d.d) * 0.1;
    std::vector<uint32_t> col(d.d);
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            double z = 0;
            if (p.fault && x > faultX + 0.2 * y) z -= throwZ;
            uint32_t zi = 0;
            std::fill(col.begin(), col.end(), p.air ? 0u : layers.back().value);
            for (const Layer& l : layers) {
                double t = l.thickness + l.ax * std::sin(l.fx * x + l.phase) + l.ay * std::cos(l.fy * y + l.phase);
                if (p.pinchOuts) t -= l.ax * 1.5;  // thins to zero in places
                if (t <= 0) continue;
                z += t;
                const double zc = std::clamp(z, 0.0, double(d.d));
                for (; zi < uint32_t(zc); ++zi) col[zi] = l.value;
            }
            if (p.air) {
                const double surface = d.d * (0.75 + 0.1 * std::sin(0.1 * x) * std::cos(0.13 * y));
                for (uint32_t k = uint32_t(std::max(0.0, surface)); k < d.d; ++k) col[k] = 0;
            } else {
                for (; zi < d.d; ++zi) col[zi] = layers.back().value;
            }
            for (uint32_t k = 0; k < d.d; ++k) v.set(x, y, k, col[k]);
        }
    return v;
}

inline Volume makeNoise(Dims dims, AttrType type, uint32_t values, uint64_t seed) {
    std::mt19937_64 rng(seed);
    Volume v = Volume::create({dims, type, std::nullopt}).value();
    for (uint64_t i = 0; i < dims.voxels(); ++i) v.set(i, uint32_t(rng() % values));
    return v;
}

}  // namespace qs::test

namespace qs::test {

// Columns with hundreds of runs: alternating values with random run lengths that are
// correlated across neighbouring columns (so it stays "layered", only very thin).
inline Volume makeManyRuns(Dims dims, AttrType type, uint64_t seed) {
    std::mt19937_64 rng(seed);
    Volume v = Volume::create({dims, type, std::nullopt}).value();
    std::vector<uint32_t> bounds;
    uint32_t z = 0;
    while (z < dims.d) {
        z += 1 + uint32_t(rng() % 3);
        bounds.push_back(z);
    }
    for (uint32_t y = 0; y < dims.h; ++y)
        for (uint32_t x = 0; x < dims.w; ++x) {
            const uint32_t shift = (x / 7 + y / 5) % 2;
            size_t b = 0;
            for (uint32_t k = 0; k < dims.d; ++k) {
                while (b < bounds.size() && bounds[b] + shift <= k) ++b;
                v.set(x, y, k, uint32_t(1 + (b % 3) + (b % 7 == 0 ? 3 : 0)));
            }
        }
    return v;
}

inline Volume makeConstant(Dims dims, AttrType type, uint32_t value) {
    Volume v = Volume::create({dims, type, std::nullopt}).value();
    for (uint64_t i = 0; i < dims.voxels(); ++i) v.set(i, value);
    return v;
}

// The wide vector (wide_4294967295x1x2_u8.qs: value 1, red, in the low child of the
// root, 2, green, in the high child) seen from beside the root's split plane: the pixels
// that show something, and those of them that do not show the colour of the `low` (or
// the high) half.
struct HalfHits {
    uint32_t hits = 0, wrong = 0;
};
inline HalfHits halfHits(const Image& img, bool low) {
    HalfHits h;
    for (uint32_t py = 0; py < img.height; ++py)
        for (uint32_t px = 0; px < img.width; ++px) {
            if (!std::isfinite(img.depthAt(px, py))) continue;
            ++h.hits;
            const float* p = img.pixel(px, py);
            h.wrong += low ? !(p[0] > 0 && p[1] == 0) : !(p[1] > 0 && p[0] == 0);
        }
    return h;
}

}  // namespace qs::test
