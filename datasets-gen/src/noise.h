// QuadStack datasets — bit-reproducible hashing, noise and shape functions.
//
// Everything here is integer hashing or IEEE-754 double arithmetic using only the
// operations the standard requires to be correctly rounded (+ - * / sqrt) and exact
// ones (floor, comparisons, integer conversions). Compiled with -ffp-contract=off (no
// fused multiply-add), these give the same bits on every conforming machine, unlike
// libm's sin/exp/pow, whose last bits differ between library versions.
//
// Noise is gradient noise (Perlin, "Improving noise", SIGGRAPH 2002: quintic fade,
// hashed lattice gradients) with a 64-bit integer hash instead of a permutation table,
// so it has no period and any seed is as good as any other.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace qs::gen::detail {

// SplitMix64 finaliser: a bijective 64-bit mix.
inline uint64_t mix64(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
inline uint64_t hash2(uint64_t seed, int64_t a, int64_t b) {
    return mix64(mix64(seed ^ uint64_t(a) * 0xD6E8FEB86659FD93ull) ^ uint64_t(b) * 0xA0761D6478BD642Full);
}
inline uint64_t hash3(uint64_t seed, int64_t a, int64_t b, int64_t c) {
    return mix64(hash2(seed, a, b) ^ uint64_t(c) * 0xE7037ED1A0B428DBull);
}
// Derives an independent stream from a seed and a small salt (layer id, octave...).
inline uint64_t salt(uint64_t seed, uint64_t s) { return mix64(seed * 0x2545F4914F6CDD1Dull + s); }

// Uniform double in [0, 1) from the top 53 bits of a hash.
inline double unit(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }
// Uniform in [lo, hi).
inline double uniform(uint64_t h, double lo, double hi) { return lo + (hi - lo) * unit(h); }

inline double clamp01(double t) { return t < 0 ? 0 : t > 1 ? 1 : t; }
inline double lerp(double a, double b, double t) { return a + (b - a) * t; }
// Hermite smoothstep of t clamped to [0, 1].
inline double smoothstep(double t) {
    t = clamp01(t);
    return t * t * (3 - 2 * t);
}
// Quintic fade of Perlin's improved noise: C2 at the lattice points.
inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

inline int64_t floorToInt(double v) { return int64_t(std::floor(v)); }

// sin(2π t) to about 1e-6, by range reduction and a Taylor polynomial on [-π/2, π/2].
inline double sinTurns(double t) {
    t -= std::floor(t);          // [0, 1)
    double u = t < 0.5 ? t : t - 1;  // [-0.5, 0.5)
    if (u > 0.25) u = 0.5 - u;
    if (u < -0.25) u = -0.5 - u;     // sin(π − a) = sin(a)
    const double a = u * 6.283185307179586, a2 = a * a;
    return a * (1 + a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880 - a2 / 39916800)))));
}
inline double cosTurns(double t) { return sinTurns(t + 0.25); }

// A tanh-like sigmoid: odd, monotone, ±1 beyond |x| = 3 (Padé (3,2) of tanh, clamped).
inline double softTanh(double x) {
    if (x >= 3) return 1;
    if (x <= -3) return -1;
    const double x2 = x * x;
    return x * (27 + x2) / (27 + 9 * x2);
}

// sqrt of max(v, 0): IEEE 754 §5.4.1 makes squareRoot correctly rounded, like + - * /.
inline double safeSqrt(double v) { return v > 0 ? std::sqrt(v) : 0.0; }

// 2D gradient noise in about [-1, 1], zero at the lattice points.
inline double gradient2(uint64_t h, double dx, double dy) {
    switch (h >> 61) {  // eight directions: the axes and the diagonals
        case 0: return dx + dy;
        case 1: return dx - dy;
        case 2: return -dx + dy;
        case 3: return -dx - dy;
        case 4: return 1.4142135623730951 * dx;
        case 5: return -1.4142135623730951 * dx;
        case 6: return 1.4142135623730951 * dy;
        default: return -1.4142135623730951 * dy;
    }
}
inline double noise2(uint64_t seed, double x, double y) {
    const int64_t ix = floorToInt(x), iy = floorToInt(y);
    const double fx = x - double(ix), fy = y - double(iy);
    const double u = fade(fx), v = fade(fy);
    const double n00 = gradient2(hash2(seed, ix, iy), fx, fy);
    const double n10 = gradient2(hash2(seed, ix + 1, iy), fx - 1, fy);
    const double n01 = gradient2(hash2(seed, ix, iy + 1), fx, fy - 1);
    const double n11 = gradient2(hash2(seed, ix + 1, iy + 1), fx - 1, fy - 1);
    return lerp(lerp(n00, n10, u), lerp(n01, n11, u), v);
}

// 3D gradient noise in about [-1, 1] (the twelve cube-edge gradients of Perlin 2002).
inline double gradient3(uint64_t h, double x, double y, double z) {
    switch ((h >> 32) % 12) {
        case 0: return x + y;
        case 1: return -x + y;
        case 2: return x - y;
        case 3: return -x - y;
        case 4: return x + z;
        case 5: return -x + z;
        case 6: return x - z;
        case 7: return -x - z;
        case 8: return y + z;
        case 9: return -y + z;
        case 10: return y - z;
        default: return -y - z;
    }
}
inline double noise3(uint64_t seed, double x, double y, double z) {
    const int64_t ix = floorToInt(x), iy = floorToInt(y), iz = floorToInt(z);
    const double fx = x - double(ix), fy = y - double(iy), fz = z - double(iz);
    const double u = fade(fx), v = fade(fy), w = fade(fz);
    double c[2][2];
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j) {
            const double a = gradient3(hash3(seed, ix, iy + j, iz + k), fx, fy - j, fz - k);
            const double b = gradient3(hash3(seed, ix + 1, iy + j, iz + k), fx - 1, fy - j, fz - k);
            c[k][j] = lerp(a, b, u);
        }
    return lerp(lerp(c[0][0], c[0][1], v), lerp(c[1][0], c[1][1], v), w);
}

// Fractal sum of `octaves` octaves of 2D noise at base wavelength `wavelength` (same
// units as x and y); amplitude halves per octave, normalised to about [-1, 1]. Each
// octave is rotated (by atan(3/4)) and shifted by a seeded offset, so no lattice line
// of any octave lines up with the axes: a straight section through the field does not
// show the lattice's period.
inline double fbm2(uint64_t seed, double x, double y, double wavelength, int octaves, double gain = 0.5) {
    double f = 1.0 / wavelength, amp = 1, sum = 0, norm = 0;
    double u = x, v = y;
    for (int o = 0; o < octaves; ++o) {
        const uint64_t s = salt(seed, uint64_t(o));
        const double ru = 0.8 * u - 0.6 * v, rv = 0.6 * u + 0.8 * v;
        u = ru, v = rv;
        sum += amp * noise2(s, u * f + unit(mix64(s)), v * f + unit(mix64(s + 1)));
        norm += amp;
        amp *= gain;
        f *= 2;
    }
    return sum / norm * 1.6;  // single-octave noise rarely exceeds ±0.6
}

}  // namespace qs::gen::detail
