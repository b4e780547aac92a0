// QuadStack GL — the per-ray arithmetic of qs/render.h in GLSL 4.5: the camera ray, plane
// crossings, slab lookups, the two sinks (surface, composite) and the output. It is the
// port of libqs/include/qs/detail/render_kernel.h, expression for expression and in the
// same order, so that segment boundaries are the CPU's. `precise` keeps the compiler
// from fusing multiplies and adds that the CPU code (built with -ffp-contract=off)
// evaluates separately.
//
// The program that includes it declares the bindings it reads; this part uses the
// frame uniforms and the transfer function table below.

layout(local_size_x = 8, local_size_y = 8) in;

layout(rgba32f, binding = 0) uniform writeonly image2D uColour;
layout(r32f, binding = 1) uniform writeonly image2D uDepth;

// Transfer function texels {r, g, b, k} (k: optical density per voxel, log2 units;
// 0: not shown), one per palette index (QuadStack) or per dense texture value.
layout(std430, binding = 0) readonly buffer TfTexels { vec4 tfTexel[]; };

uniform uvec2 uSize;       // image width, height (pixels)
uniform vec3 uEye, uF, uR, uU;
uniform vec4 uScale;       // tanX, tanY, 2 / width, 2 / height
uniform uint uOrtho;       // 1: orthographic (tanX, tanY: the view's half extents)
uniform ivec3 uClipLo;     // clip box [lo, hi) (voxels)
uniform ivec3 uClipHi;
uniform uint uMode;        // 0 surface, 1 composite
uniform vec4 uBackground;  // straight RGBA

const float kTauOpaque = 8.0;
const float kMinDirection = 1e-12;
const float kInf = uintBitsToFloat(0x7F800000u);
const uint kNoKey = 0xFFFFFFFFu;
const int kNoAxis = 3;

// The ray of this invocation.
vec3 rO, rD, rInv;
bvec3 rPos;

float planeT(int axis, int k) {
    precise float t = (float(k) - rO[axis]) * rInv[axis];
    return t;
}
float slabEntry(int axis, int s) { return planeT(axis, s + (rPos[axis] ? 0 : 1)); }
float slabExit(int axis, int s) { return planeT(axis, s + (rPos[axis] ? 1 : 0)); }
float rangeEntry(int axis, int lo, int hi) { return planeT(axis, rPos[axis] ? lo : hi); }
float rangeExit(int axis, int lo, int hi) { return planeT(axis, rPos[axis] ? hi : lo); }

// The largest float below 2^31: int() of it is defined, and the GL ray caster takes
// dimensions below 2^31, so every position in the volume passes the clamp unchanged.
const float kMaxPosition = 2147483520.0;
int floorGuess(int axis, float t) {
    precise float p = rO[axis] + t * rD[axis];
    p = clamp(p, -kMaxPosition, kMaxPosition);
    return int(floor(p));
}
// The slab the ray is in just after t: slabEntry(s) <= t < slabExit(s).
int slabAfter(int axis, float t) {
    int s = floorGuess(axis, t);
    for (int i = 0; i < 4 && slabEntry(axis, s) > t; ++i) s += rPos[axis] ? -1 : 1;
    for (int i = 0; i < 4 && slabExit(axis, s) <= t; ++i) s += rPos[axis] ? 1 : -1;
    return s;
}
bool insideAfter(int axis, int lo, int hi, float t) { return rangeEntry(axis, lo, hi) <= t && rangeExit(axis, lo, hi) > t; }

int entryAxis(float t0, float tx, float ty, float tz) { return tx == t0 ? 0 : ty == t0 ? 1 : tz == t0 ? 2 : kNoAxis; }
int voxelEntryAxis(int x, int y, int z, float t0) { return entryAxis(t0, slabEntry(0, x), slabEntry(1, y), slabEntry(2, z)); }
int columnEntryAxis(int x, int y, float t0) { return voxelEntryAxis(x, y, slabAfter(2, t0), t0); }

// How a sink learns the entering face of a surface hit (computed only on a hit).
const int kAxisNone = 0;    // a covered region: no voxel
const int kAxisColumn = 1;  // column (v.x, v.y), z from the piece start
const int kAxisVoxel = 2;   // voxel v

// --- Sinks (qs/render.h "Composite mode", "Surface mode") ----------------------------
uint sKey = kNoKey;
float sK = 0.0, sT0 = 0.0, sT1 = 0.0;
vec3 sRgb = vec3(0.0), sC = vec3(0.0);
float sTau = 0.0, sDepth = kInf;
bool sDone = false;

void sinkFlush() {
    if (sKey == kNoKey) return;
    precise float tau = sTau + sK * (sT1 - sT0);
    precise float w = exp2(-sTau) - exp2(-tau);
    precise vec3 c = sC + w * sRgb;
    sC = c;
    sTau = tau;
    sKey = kNoKey;
}
bool sinkOpaque() {
    precise float w = exp2(-sTau);
    precise vec3 c = sC + w * sRgb;
    sC = c;
    sKey = kNoKey;
    sDone = true;
    return true;
}
bool compositeOver() {
    precise float tau = sTau + sK * (sT1 - sT0);
    return tau > kTauOpaque && sinkOpaque();
}
// Adds the piece [t0, t1) of value `key`; true when the ray is finished.
bool sinkAdd(uint key, vec4 tex, float t0, float t1, int axisKind, ivec3 v) {
    if (uMode == 0u) {
        if (tex.w == 0.0) return false;
        int axis = axisKind == kAxisColumn ? columnEntryAxis(v.x, v.y, t0)
                 : axisKind == kAxisVoxel  ? voxelEntryAxis(v.x, v.y, v.z, t0)
                                           : kNoAxis;
        const float kShade[4] = float[4](0.25 + 0.75 * 0.36, 0.25 + 0.75 * 0.48, 0.25 + 0.75 * 0.80, 1.0);
        precise vec3 c = kShade[axis] * tex.rgb;
        sC = c;
        sDepth = t0;
        sDone = true;
        return true;
    }
    if (key == sKey && t0 == sT1) {
        sT1 = t1;
        return compositeOver();
    }
    sinkFlush();
    if (tex.w == 0.0) return false;
    sKey = key;
    sK = tex.w;
    sRgb = tex.rgb;
    sT0 = t0;
    sT1 = t1;
    if (sDepth == kInf) sDepth = t0;
    return compositeOver();
}

void sinkFinish(ivec2 px) {
    float T;
    if (uMode == 0u) {
        T = sDone ? 0.0 : 1.0;
    } else {
        sinkFlush();
        T = sDone ? 0.0 : exp2(-sTau);
    }
    precise vec3 rgb = sC + T * uBackground.a * uBackground.rgb;
    precise float a = (1.0 - T) + T * uBackground.a;
    imageStore(uColour, px, vec4(rgb, a));
    imageStore(uDepth, px, vec4(sDepth));
}

// Makes the ray of pixel px (qs/render.h "Camera").
void makeRayAt(ivec2 px) {
    precise float sx = ((float(px.x) + 0.5) * uScale.z - 1.0) * uScale.x;
    precise float sy = (1.0 - (float(px.y) + 0.5) * uScale.w) * uScale.y;
    precise vec3 d, o;
    if (uOrtho != 0u) {
        o = uEye + sx * uR + sy * uU;
        d = uF;
    } else {
        o = uEye;
        d = uF + sx * uR + sy * uU;
    }
    precise float len = sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    for (int a = 0; a < 3; ++a) {
        precise float v = d[a] / len;
        if (abs(v) < kMinDirection) v = v < 0.0 ? -kMinDirection : kMinDirection;
        rO[a] = o[a];
        rD[a] = v;
        rInv[a] = 1.0 / v;
        rPos[a] = v > 0.0;
    }
}

// Makes the ray of this invocation's pixel; false outside the image.
bool makeRay(out ivec2 px) {
    px = ivec2(gl_GlobalInvocationID.xy);
    if (uint(px.x) >= uSize.x || uint(px.y) >= uSize.y) return false;
    makeRayAt(px);
    return true;
}

// The ray's range [tIn, tOut) inside the clip box.
vec2 clipRange() {
    float tIn = 0.0, tOut = kInf;
    for (int a = 0; a < 3; ++a) {
        tIn = max(tIn, rangeEntry(a, uClipLo[a], uClipHi[a]));
        tOut = min(tOut, rangeExit(a, uClipLo[a], uClipHi[a]));
    }
    return vec2(tIn, tOut);
}
