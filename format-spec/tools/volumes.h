// Seeded layered volumes for the test vectors. Integer arithmetic only, so the same
// seed gives the same voxels on every platform and compiler.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "qs/volume.h"

namespace qs::vectors {

// 64-bit LCG (Knuth's MMIX constants); next(n) is uniform enough in [0, n) for test data.
struct Lcg {
    uint64_t state;
    uint32_t next(uint32_t n) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return uint32_t((state >> 33) % n);
    }
};

// Triangle wave of period 2p with values in [0, p].
inline uint32_t triangle(uint64_t u, uint32_t p) {
    u %= 2ull * p;
    return uint32_t(u < p ? u : 2ull * p - u);
}

// Value of material m (1..5) for an attribute type: small for u8, spread out for u16 and
// u32 so their palettes need the wide types.
inline uint32_t materialValue(uint32_t m, AttrType t) {
    switch (t) {
        case AttrType::kU8: return m;
        case AttrType::kU16: return m * 1000 + 3;
        case AttrType::kU32: return m * 100000000u + 7;
    }
    return m;
}

struct LayeredSpec {
    Dims dims;
    AttrType type = AttrType::kU8;
    uint32_t layers = 6;
    uint64_t seed = 1;
    bool air = true;    // value 0 above a wavy surface
    bool fault = true;  // a vertical offset across an oblique line
};

// Units bottom-up whose thickness varies as triangle waves; some thin to zero (pinch-outs).
inline Volume layered(const LayeredSpec& s) {
    const Dims d = s.dims;
    Volume v = Volume::create({d, s.type, std::nullopt}).value();
    Lcg rng{s.seed * 0x9E3779B97F4A7C15ull + 1};
    struct Unit {
        uint32_t value, base, amp, period, px, py, phase, pinch;
    };
    std::vector<Unit> units;
    const uint32_t base = std::max(1u, d.d / (s.layers + 1));
    for (uint32_t i = 0; i < s.layers; ++i) {
        Unit u;
        u.value = materialValue(1 + rng.next(5), s.type);
        u.base = base;
        u.amp = rng.next(2 * base + 1);
        u.period = 5 + rng.next(20);
        u.px = 1 + rng.next(3);
        u.py = 1 + rng.next(3);
        u.phase = rng.next(2 * u.period);
        u.pinch = rng.next(2) ? base + u.amp / 2 : 0;  // thins to zero where the wave is low
        units.push_back(u);
    }
    const int64_t depth = d.d;
    auto clampZ = [&](int64_t z) { return uint32_t(std::clamp<int64_t>(z, 0, depth)); };
    std::vector<uint32_t> col(d.d);
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            int64_t z = s.fault && 3ull * x > 3ull * d.w / 2 + y ? -int64_t(d.d / 8) : 0;
            std::fill(col.begin(), col.end(), s.air ? 0u : units.back().value);
            for (const Unit& u : units) {
                const int64_t t = int64_t(u.base) +
                                  int64_t(u.amp) * triangle(uint64_t(x) * u.px + uint64_t(y) * u.py + u.phase, u.period) /
                                      u.period -
                                  int64_t(u.pinch);
                if (t <= 0) continue;
                std::fill(col.begin() + clampZ(z), col.begin() + clampZ(z + t), u.value);
                z += t;
            }
            if (s.air) {
                const int64_t surface = depth * 3 / 4 + int64_t(triangle(x + 2ull * y, 17)) * (depth / 8) / 17;
                std::fill(col.begin() + clampZ(surface), col.end(), 0u);
            }
            for (uint32_t k = 0; k < d.d; ++k) v.set(x, y, k, col[k]);
        }
    return v;
}

// Independent random values in [0, values): a deep tree with many small leaves.
inline Volume noise(Dims d, AttrType type, uint32_t values, uint64_t seed) {
    Volume v = Volume::create({d, type, std::nullopt}).value();
    Lcg rng{seed};
    for (uint64_t i = 0; i < d.voxels(); ++i) v.set(i, rng.next(values));
    return v;
}

}  // namespace qs::vectors
