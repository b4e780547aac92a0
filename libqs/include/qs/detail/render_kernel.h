// QuadStack — the per-ray arithmetic shared by every CPU ray caster (qs/render.h defines
// the image it computes): camera rays, plane crossings, slab lookups, the run compositor
// of both modes, the voxel DDA used by the grid baselines, and the tile loop.
//
// Everything here is inline and float32 so that the QuadStack ray caster and the
// baselines evaluate the same expressions in the same order: their segment boundaries
// and therefore their images agree bit for bit. Translation units that use it are
// compiled with -ffp-contract=off (no fused multiply-add that one of them might get and
// another not).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "qs/detail/parallel.h"
#include "qs/quadstack.h"
#include "qs/render.h"

namespace qs::detail::render {

inline constexpr float kTauOpaque = 8.0f;        // optical depth (log2) at which T < 1/256
inline constexpr float kMinDirection = 1e-12f;   // |dir| components are at least this
inline constexpr float kOpaqueDensity = 1e30f;   // optical density of opacity 1
inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline constexpr uint32_t kNoKey = 0xFFFFFFFFu;
inline constexpr int kNoAxis = 3;
inline constexpr uint32_t kTile = 16;  // pixels per tile side

// The light of surface mode: shade per entering face axis (x, y, z, none), 0.25 + 0.75·|L|.
inline constexpr float kShade[4] = {0.25f + 0.75f * 0.36f, 0.25f + 0.75f * 0.48f, 0.25f + 0.75f * 0.80f, 1.0f};

struct Ray {
    float o[3];    // eye
    float d[3];    // unit direction, no component of magnitude < kMinDirection
    float inv[3];  // 1 / d
    bool pos[3];   // d > 0
};

// The crossing of plane {axis = k}: the one formula every implementation uses.
inline float planeT(const Ray& r, int axis, int64_t k) { return (float(k) - r.o[axis]) * r.inv[axis]; }
// Entry and exit crossings of slab s (the voxels [s, s + 1) along axis).
inline float slabEntry(const Ray& r, int axis, int64_t s) { return planeT(r, axis, s + (r.pos[axis] ? 0 : 1)); }
inline float slabExit(const Ray& r, int axis, int64_t s) { return planeT(r, axis, s + (r.pos[axis] ? 1 : 0)); }
// Entry and exit crossings of the range of slabs [lo, hi).
inline float rangeEntry(const Ray& r, int axis, int64_t lo, int64_t hi) { return planeT(r, axis, r.pos[axis] ? lo : hi); }
inline float rangeExit(const Ray& r, int axis, int64_t lo, int64_t hi) { return planeT(r, axis, r.pos[axis] ? hi : lo); }

// The clamp (±2^33, beyond any plane of a volume: dimensions are below 2^32) only keeps
// the conversion defined; every position in or near the volume passes unchanged.
inline constexpr float kMaxPosition = 0x1p33f;
inline int64_t floorGuess(const Ray& r, int axis, float t) {
    const float p = std::clamp(r.o[axis] + t * r.d[axis], -kMaxPosition, kMaxPosition);
    return int64_t(std::floor(p));
}

// The slab the ray is in just after t: slabEntry(s) <= t < slabExit(s). The float guess
// is off by at most one; the corrections compare crossings, which makes the answer
// consistent with every other crossing test. (Each loop runs at most twice.)
inline int64_t slabAfter(const Ray& r, int axis, float t) {
    int64_t s = floorGuess(r, axis, t);
    for (int i = 0; i < 4 && slabEntry(r, axis, s) > t; ++i) s += r.pos[axis] ? -1 : 1;
    for (int i = 0; i < 4 && slabExit(r, axis, s) <= t; ++i) s += r.pos[axis] ? 1 : -1;
    return s;
}
// The slab the ray is in just before t: slabEntry(s) < t <= slabExit(s).
inline int64_t slabBefore(const Ray& r, int axis, float t) {
    int64_t s = floorGuess(r, axis, t);
    for (int i = 0; i < 4 && slabEntry(r, axis, s) >= t; ++i) s += r.pos[axis] ? -1 : 1;
    for (int i = 0; i < 4 && slabExit(r, axis, s) < t; ++i) s += r.pos[axis] ? 1 : -1;
    return s;
}

// Whether the ray is inside [lo, hi) along axis just after t.
inline bool insideAfter(const Ray& r, int axis, int64_t lo, int64_t hi, float t) {
    return rangeEntry(r, axis, lo, hi) <= t && rangeExit(r, axis, lo, hi) > t;
}

// The entering face of the voxel whose piece starts at t0: the first axis (x, y, z) whose
// slab entry crossing is t0; kNoAxis when none is (the eye is inside the voxel).
inline int entryAxis(float t0, float txEntry, float tyEntry, float tzEntry) {
    return txEntry == t0 ? 0 : tyEntry == t0 ? 1 : tzEntry == t0 ? 2 : kNoAxis;
}
inline int voxelEntryAxis(const Ray& r, int64_t x, int64_t y, int64_t z, float t0) {
    return entryAxis(t0, slabEntry(r, 0, x), slabEntry(r, 1, y), slabEntry(r, 2, z));
}
// The entering face at t0 when only the column (x, y) is known.
inline int columnEntryAxis(const Ray& r, int64_t x, int64_t y, float t0) {
    return voxelEntryAxis(r, x, y, slabAfter(r, 2, t0), t0);
}

// A transfer-function entry as the ray casters use it (also the GPU table's vec4).
struct TfTexel {
    float rgb[3] = {0, 0, 0};
    float k = 0;  // optical density per voxel (log2 units); 0: not shown
};

inline TfTexel makeTexel(const TfEntry& e) {
    TfTexel t;
    for (int c = 0; c < 3; ++c) t.rgb[c] = e.rgb[c];
    if (!e.shown()) return t;
    t.k = e.opacity >= 1.0f ? kOpaqueDensity : -std::log2(1.0f - e.opacity);
    if (!(t.k > 0.0f)) t.k = std::numeric_limits<float>::min();  // tiny opacities are still shown
    return t;
}

// Texels of attribute values: a table for values below `tableSize`, the transfer
// function's rule above (u32 volumes).
class ValueTexels {
public:
    ValueTexels(const TransferFunction& tf, uint32_t tableSize) : mTf(&tf), mTable(tableSize) {
        for (uint32_t v = 0; v < tableSize; ++v) mTable[v] = makeTexel(tf.lookup(v));
    }
    TfTexel operator()(uint32_t v) const { return v < mTable.size() ? mTable[v] : makeTexel(mTf->lookup(v)); }

private:
    const TransferFunction* mTf;
    std::vector<TfTexel> mTable;
};

// What one ray leaves in the image.
struct PixelOut {
    float rgba[4] = {0, 0, 0, 0};
    float depth = kInf;
};

// The run compositor (qs/render.h, "Composite mode"). Pieces arrive in increasing t with
// positive length; `key` identifies the attribute value (same key, same texel).
class CompositeSink {
public:
    static constexpr RenderMode kMode = RenderMode::kComposite;

    // Returns true when the ray is finished (opaque). axisOf is not used.
    template <typename AxisFn>
    bool add(uint32_t key, const TfTexel& tex, float t0, float t1, AxisFn&&) {
        if (key == mKey && t0 == mT1) {
            mT1 = t1;
            return mTau + mK * (mT1 - mT0) > kTauOpaque && opaque();
        }
        flush();
        if (tex.k == 0.0f) return false;
        mKey = key;
        mK = tex.k;
        for (int c = 0; c < 3; ++c) mRgb[c] = tex.rgb[c];
        mT0 = t0, mT1 = t1;
        if (mDepth == kInf) mDepth = t0;
        return mTau + mK * (mT1 - mT0) > kTauOpaque && opaque();
    }
    bool done() const { return mDone; }
    // Whether a shown piece has arrived.
    bool started() const { return mDepth != kInf; }

    void finish(const std::array<float, 4>& bg, PixelOut& out) {
        flush();
        const float T = mDone ? 0.0f : std::exp2(-mTau);
        for (int c = 0; c < 3; ++c) out.rgba[c] = mC[c] + T * bg[3] * bg[c];
        out.rgba[3] = (1.0f - T) + T * bg[3];
        out.depth = mDepth;
    }

private:
    void flush() {
        if (mKey == kNoKey) return;
        const float tau = mTau + mK * (mT1 - mT0);
        const float w = std::exp2(-mTau) - std::exp2(-tau);
        for (int c = 0; c < 3; ++c) mC[c] += w * mRgb[c];
        mTau = tau;
        mKey = kNoKey;
    }
    bool opaque() {
        const float w = std::exp2(-mTau);
        for (int c = 0; c < 3; ++c) mC[c] += w * mRgb[c];
        mKey = kNoKey;
        mDone = true;
        return true;
    }

    uint32_t mKey = kNoKey;
    float mK = 0, mT0 = 0, mT1 = 0;
    float mRgb[3] = {0, 0, 0};
    float mC[3] = {0, 0, 0};
    float mTau = 0;
    float mDepth = kInf;
    bool mDone = false;
};

// Surface mode: the first piece of a shown value is the hit.
class SurfaceSink {
public:
    static constexpr RenderMode kMode = RenderMode::kSurface;

    // axisOf() returns the entering face axis of the voxel whose piece starts at t0.
    template <typename AxisFn>
    bool add(uint32_t, const TfTexel& tex, float t0, float, AxisFn&& axisOf) {
        if (tex.k == 0.0f) return false;
        const float s = kShade[axisOf()];
        for (int c = 0; c < 3; ++c) mC[c] = s * tex.rgb[c];
        mDepth = t0;
        mDone = true;
        return true;
    }
    bool done() const { return mDone; }
    bool started() const { return mDone; }

    void finish(const std::array<float, 4>& bg, PixelOut& out) {
        const float T = mDone ? 0.0f : 1.0f;
        for (int c = 0; c < 3; ++c) out.rgba[c] = mC[c] + T * bg[3] * bg[c];
        out.rgba[3] = (1.0f - T) + T * bg[3];
        out.depth = mDepth;
    }

private:
    float mC[3] = {0, 0, 0};
    float mDepth = kInf;
    bool mDone = false;
};

// Voxel DDA (Amanatides & Woo 1987) over the voxels of the box [b0, b1) for t in [ta, tb)
// (the ray is inside the box there). valueAt(x, y, z) gives the key of a voxel and
// texelOf(key) its texel (called when the key changes). Crossings are computed with
// planeT from the voxel index, never accumulated, so the pieces are exactly the canonical
// ones. Returns true when the sink finished the ray.
template <typename Sink, typename ValueAt, typename TexelOf>
bool voxelDda(const Ray& r, const int64_t (&b0)[3], const int64_t (&b1)[3], float ta, float tb, Sink& sink,
              ValueAt&& valueAt, TexelOf&& texelOf) {
    int64_t p[3];
    float next[3];
    for (int a = 0; a < 3; ++a) {
        p[a] = std::clamp(slabAfter(r, a, ta), b0[a], b1[a] - 1);
        next[a] = slabExit(r, a, p[a]);
    }
    uint32_t key = kNoKey;
    TfTexel tex;
    float t = ta;
    for (;;) {
        const float te = std::min(std::min(next[0], next[1]), std::min(next[2], tb));
        if (te > t) {
            const uint32_t v = valueAt(p[0], p[1], p[2]);
            if (v != key) key = v, tex = texelOf(v);
            if (sink.add(key, tex, t, te, [&] { return voxelEntryAxis(r, p[0], p[1], p[2], t); })) return true;
        }
        if (te >= tb) return false;
        const int a = next[0] == te ? 0 : next[1] == te ? 1 : 2;
        p[a] += r.pos[a] ? 1 : -1;
        if (p[a] < b0[a] || p[a] >= b1[a]) return false;
        next[a] = slabExit(r, a, p[a]);
        t = te;
    }
}

// The ray of pixel (px, py) and the frame-constant part of it.
struct CameraFrame {
    float eye[3], f[3], r[3], u[3];
    float tanX = 0, tanY = 0, sxScale = 0, syScale = 0;
    bool ortho = false;  // orthographic: tanX, tanY are the view's half extents (display units)
};

inline CameraFrame makeCameraFrame(const Camera& c, uint32_t width, uint32_t height) {
    auto sub = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    };
    auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    };
    auto norm = [](std::array<double, 3> a) {
        const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        return std::array<double, 3>{a[0] / l, a[1] / l, a[2] / l};
    };
    const auto f = norm(sub(c.target, c.eye));
    const auto r = norm(cross(f, c.up));
    const auto u = cross(r, f);
    CameraFrame cf;
    for (int a = 0; a < 3; ++a) {  // display space -> voxel space (qs/render.h "Camera")
        const double s = c.scale[size_t(a)];
        cf.eye[a] = float(c.eye[a] / s);
        cf.f[a] = float(f[a] / s);
        cf.r[a] = float(r[a] / s);
        cf.u[a] = float(u[a] / s);
    }
    cf.ortho = c.orthographic();
    const double tanY = cf.ortho ? c.orthoHeight / 2.0 : std::tan(c.fovY * 3.14159265358979323846 / 360.0);
    cf.tanY = float(tanY);
    cf.tanX = float(tanY * width / height);
    cf.sxScale = float(2.0 / width);
    cf.syScale = float(2.0 / height);
    return cf;
}

inline Ray pixelRay(const CameraFrame& c, uint32_t px, uint32_t py) {
    const float sx = ((float(px) + 0.5f) * c.sxScale - 1.0f) * c.tanX;
    const float sy = (1.0f - (float(py) + 0.5f) * c.syScale) * c.tanY;
    float d[3], o[3];
    for (int a = 0; a < 3; ++a) {
        if (c.ortho) {
            o[a] = c.eye[a] + sx * c.r[a] + sy * c.u[a];
            d[a] = c.f[a];
        } else {
            o[a] = c.eye[a];
            d[a] = c.f[a] + sx * c.r[a] + sy * c.u[a];
        }
    }
    const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    Ray ray;
    for (int a = 0; a < 3; ++a) {
        float v = d[a] / len;
        if (std::fabs(v) < kMinDirection) v = v < 0.0f ? -kMinDirection : kMinDirection;
        ray.o[a] = o[a];
        ray.d[a] = v;
        ray.inv[a] = 1.0f / v;
        ray.pos[a] = v > 0.0f;
    }
    return ray;
}

// The ray's parameter range [tIn, tOut) inside the clip box; tIn >= tOut: a miss.
struct RayRange {
    float tIn = 0, tOut = 0;
};
inline RayRange clipRange(const Ray& r, const Box& b) {
    const int64_t lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
    RayRange rr{0.0f, kInf};
    for (int a = 0; a < 3; ++a) {
        rr.tIn = std::max(rr.tIn, rangeEntry(r, a, lo[a], hi[a]));
        rr.tOut = std::min(rr.tOut, rangeExit(r, a, lo[a], hi[a]));
    }
    return rr;
}

inline Box clipBoxOf(const RenderSettings& s, const Dims& d) {
    return s.clip ? *s.clip : Box{0, 0, 0, d.w, d.h, d.d};
}

// Renders a frame: for every pixel (in 16 × 16 tiles over `threads` workers) makes its
// ray and calls castRay(ray, range, sink) with a fresh sink of the settings' mode when
// the ray meets the clip box; the sink's result goes to the image. castRay must be
// callable with both sink types. The caller has checked the settings.
template <typename CastRay>
void renderFrame(const RenderSettings& s, const Dims& dims, Image& out, CastRay&& castRay) {
    out.width = s.width;
    out.height = s.height;
    out.rgba.assign(size_t(s.width) * s.height * 4, 0.0f);
    out.depth.assign(size_t(s.width) * s.height, kInf);
    const CameraFrame cf = makeCameraFrame(s.camera, s.width, s.height);
    const Box clip = clipBoxOf(s, dims);
    const uint32_t tilesX = (s.width + kTile - 1) / kTile, tilesY = (s.height + kTile - 1) / kTile;
    parallelFor(uint64_t(tilesX) * tilesY, s.threads, [&](uint64_t tile) {
        const uint32_t x0 = uint32_t(tile % tilesX) * kTile, y0 = uint32_t(tile / tilesX) * kTile;
        for (uint32_t py = y0; py < std::min(y0 + kTile, s.height); ++py)
            for (uint32_t px = x0; px < std::min(x0 + kTile, s.width); ++px) {
                const Ray ray = pixelRay(cf, px, py);
                const RayRange rr = clipRange(ray, clip);
                PixelOut po;
                auto run = [&](auto sink) {
                    if (rr.tIn < rr.tOut) castRay(ray, rr, clip, sink);
                    sink.finish(s.background, po);
                };
                if (s.mode == RenderMode::kSurface)
                    run(SurfaceSink{});
                else
                    run(CompositeSink{});
                const size_t i = size_t(py) * s.width + px;
                for (int c = 0; c < 4; ++c) out.rgba[4 * i + c] = po.rgba[c];
                out.depth[i] = po.depth;
            }
    });
}

}  // namespace qs::detail::render
