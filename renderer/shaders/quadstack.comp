// QuadStack GL — the QuadStack ray caster (paper §6.2, §7.1; brick intervals as §7.2
// codes them) on the file's sections as shader storage buffers: the port of
// libqs/src/render_quadstack.cpp, the traversal that qs/render.h ("The QuadStack
// traversal") writes down. Per ray a fixed path of levels and a fixed stack of column
// frames, no recursion; 32-bit integers throughout (slab indices are int: dimensions
// below 2^31).
//
// Resumable. An invocation runs at most uBudget steps of the traversal (loop iterations,
// weighted by the loops nested in them) and then stops at the next point where the rest
// of the ray can be started afresh: the start of a region, of a column, of a piece in a
// column, or of a voxel in a brick interval's piece, whose t it stores in rayState with
// the sink's state. The host dispatches again over the rays left unfinished (resumeOut)
// until none is left. Restarting at t gives the same runs as going on: the image of
// qs/render.h does not depend on where the traversal splits the ray (split pieces of one
// value are merged again by the sink, and every piece end is the same plane crossing
// either way). This keeps every invocation far below loop limits such as llvmpipe's
// 65535 iterations per invocation, and the length of one dispatch bounded on any GPU.

layout(std430, binding = 1) readonly buffer Tree { uvec2 treeNode[]; };      // firstChild, firstInterval
layout(std430, binding = 2) readonly buffer Gstacks { uvec2 interval[]; };  // attr, top
layout(std430, binding = 5) readonly buffer Mips { uint mips[]; };          // the MIPS section
// The brick pool (format 1.1, Brick_Intervals): every brick's voxels decoded at upload into
// palette indices, x fastest, then y, then z, uBrickIndexBytes (1, 2, 4) each, packed
// little-endian in words; per brick two rows: pool offset (indices), w, h, depth; z0,
// rectangle x0, y0, 0. The payload layout of the brick codec never reaches the shader.
layout(std430, binding = 9) readonly buffer BrickTable { uvec4 brickTable[]; };
layout(std430, binding = 10) readonly buffer BrickPool { uint brickPool[]; };

uniform uvec3 uDims;  // w, h, d (voxels)
uniform uint uPaletteCount;     // palette indices below it have a texel
uniform uint uBrickIndexBytes;  // bytes of a pool index

// The frame is cast in bands of rows [uBandY0, uBandY0 + uBandRows); a ray left
// unfinished keeps its state between dispatches, indexed by its pixel in the band (row
// major): the sink's state (its colour and k follow from the key) and the t at which the
// traversal goes on.
struct RayState {
    vec4 colourTau;  // sC, sTau
    vec4 times;      // sT0, sT1, sDepth, resume t
    uint key;        // sKey
};
layout(std430, binding = 6) buffer RayStates { RayState rayState[]; };
layout(std430, binding = 7) readonly buffer ResumeIn { uint resumeInCount; uint resumeIn[]; };  // as ResumeOut
// The unfinished rays: their number, then their band pixel indices.
layout(std430, binding = 8) buffer ResumeOut { uint resumeCount; uint resumeOut[]; };
uniform uint uBandY0, uBandRows;
uniform uint uPass;  // 0: the band's pixels from the start of their rays; 1: the uResumeCount rays of resumeIn
uniform uint uResumeCount;
uniform uint uBudget;  // steps per invocation and dispatch

const uint kMaxLevels = 34u;
const uint kColumnRegion = 16u;
const uint kLevelWalkRegion = kColumnRegion;
const uint kNoLevel = 0xFFFFFFFFu;
const float kSlabMargin = 1.0 / 64.0;
const uint kWildcard = 0xFFFFFFFFu;
const uint kInlineTop = 0x80000000u;
const uint kBrickAttr = 0x80000000u;  // Attr of brick interval b: kBrickAttr + b
const uint kMipmapHeaderWords = 4u;
const uint kMipmapEntryWords = 4u;
const int kIntMax = 0x7FFFFFFF;
const int kIntMin = -kIntMax - 1;

// Comparisons of unsigned heights with signed slab indices, as the CPU does in int64.
bool uGt(uint a, int b) { return b < 0 || a > uint(b); }  // int64(a) > b
int minTopMinus1(int w, uint top) {                        // min(w, int64(top) - 1)
    if (top == 0u) return min(w, -1);
    return (w < 0 || uint(w) <= top - 1u) ? w : int(top - 1u);
}

bool isBrickAttr(uint attr) { return attr >= kBrickAttr && attr != kWildcard; }
uint firstChildOf(uint n) { return treeNode[n].x; }
uint firstIntervalOf(uint n) { return treeNode[n].y; }

// --- The step budget ----------------------------------------------------------------
uint gSteps = 0u;  // steps taken in this dispatch
float gFrom;       // where this dispatch took the ray up
float gResumeAt;   // where it left it
// Stops at t when the budget is spent (and the ray has moved on in this dispatch, so
// that every dispatch makes progress).
bool suspendAt(float t) {
    if (gSteps < uBudget || !(t > gFrom)) return false;
    gResumeAt = t;
    return true;
}
const int kGoOn = 0, kFinished = 1, kSuspended = 2;

// --- The path of levels -------------------------------------------------------------
uvec4 lvRect[kMaxLevels];  // x0, y0, w, h
uint lvNode[kMaxLevels];
uint lvExact[kMaxLevels];
uint lvChildExact[kMaxLevels];

// ceil(n / 2) as n - floor(n / 2): n + 1 wraps at n = 2^32 - 1 (layout::childRect, spec §8.1).
uint lowHalf(uint n) { return n - n / 2u; }
uvec4 childRect(uvec4 r, uint i) {
    const uint wl = r.z > 1u ? lowHalf(r.z) : r.z;
    const uint hl = r.w > 1u ? lowHalf(r.w) : r.w;
    const uint nx = r.z > 1u ? 2u : 1u;
    const uint ix = i % nx, iy = i / nx;
    return uvec4(r.x + (ix != 0u ? wl : 0u), r.y + (iy != 0u ? hl : 0u), ix != 0u ? r.z - wl : wl, iy != 0u ? r.w - hl : hl);
}
uint childIndexOf(uvec4 r, uint x, uint y) {
    const uint nx = r.z > 1u ? 2u : 1u;
    const uint ix = r.z > 1u && x - r.x >= lowHalf(r.z) ? 1u : 0u;
    const uint iy = r.w > 1u && y - r.y >= lowHalf(r.w) ? 1u : 0u;
    return iy * nx + ix;
}

// --- Heights -----------------------------------------------------------------------
// Last results per heightfield record, as in the CPU's HfCache (8 slots, key = record).
uint cacheKey[8];
uvec2 cacheValue[8];
void cacheReset() {
    for (int i = 0; i < 8; ++i) cacheKey[i] = 0xFFFFFFFFu;
}

uint topAt(uint i, uint x, uint y) {
    const uint t = interval[i].y;
    if ((t & kInlineTop) != 0u) return t & 0x7FFFFFFFu;
    const uint slot = t % 8u;
    if (cacheKey[slot] == t) return cacheValue[slot].x;
    const uvec4 rec = hfRecord[t];
    const uvec4 dom = lvRect[hfDepth(rec)];
    cacheKey[slot] = t;
    const uint h = heightfieldSample(rec, dom.z, x - dom.x, y - dom.y);
    cacheValue[slot] = uvec2(h);
    return h;
}

uint ceilLog2(uint n) { return n <= 1u ? 0u : uint(findMSB(n - 1u)) + 1u; }

// Bounds of the tops of heightfield t over the columns of R from the mipmaps.
uvec2 mipRange(uint t, uvec4 R) {
    const uvec4 rec = hfRecord[t];
    if (hfCodec(rec) == 1u) return uvec2(rec.y);
    const uvec4 dom = lvRect[hfDepth(rec)];
    const uint e = kMipmapHeaderWords + t * kMipmapEntryWords;
    const uint info = mips[e + 1u], base = mips[e + 2u];
    const uint levels = info & 0xFFu, first = (info >> 8) & 0xFFu, valueBytes = (info >> 16) & 0xFFu;
    if (levels == 0u) return uvec2(0u, uDims.z);
    const uint k = min(max(ceilLog2(max(R.z, R.w)), first) - first, levels - 1u);
    const uint l = first + k;
    const uint at = mips[mips[e] + k];
    const uint levelW = (dom.z >> l) + ((dom.z & ((1u << l) - 1u)) != 0u ? 1u : 0u);
    const uint lx = R.x - dom.x, ly = R.y - dom.y;
    const uint tx0 = lx >> l, tx1 = (lx + R.z - 1u) >> l, ty0 = ly >> l, ty1 = (ly + R.w - 1u) >> l;
    uint mn = 0xFFFFFFFFu, mx = 0u;
    for (uint ty = ty0; ty <= ty1; ++ty)
        for (uint tx = tx0; tx <= tx1; ++tx) {
            gSteps += 2u;
            const uint n = ty * levelW + tx;
            uint a, b;
            if (valueBytes == 1u) {
                const uint pair = mips[at + n / 2u] >> (16u * (n % 2u));
                a = pair & 0xFFu;
                b = (pair >> 8) & 0xFFu;
            } else if (valueBytes == 2u) {
                const uint v = mips[at + n];
                a = v & 0xFFFFu;
                b = v >> 16;
            } else {
                a = mips[at + 2u * n];
                b = mips[at + 2u * n + 1u];
            }
            mn = min(mn, a);
            mx = max(mx, b);
        }
    return uvec2(mn + base, mx + base);
}

uvec2 topRange(uint i, uvec4 R) {
    const uint t = interval[i].y;
    if ((t & kInlineTop) != 0u) return uvec2(t & 0x7FFFFFFFu);
    const uint slot = t % 8u;
    if (cacheKey[slot] == t) return cacheValue[slot];
    cacheKey[slot] = t;
    const uvec2 v = mipRange(t, R);
    cacheValue[slot] = v;
    return v;
}

// --- Region analysis ----------------------------------------------------------------
// kBrick: the ray's part in the region lies inside one brick interval (attr) in every
// column, the levels above exact: a voxel DDA over the region's box in that brick.
const uint kEmpty = 0u, kCovered = 1u, kRefine = 2u, kBrick = 3u;
struct Analysis {
    uint verdict, attr, exact, walkLevel, walkLo, walkHi;
};

Analysis analyse(uint k, uint D, float a, float b) {
    const uvec4 R = lvRect[k];
    precise float za = rO.z + a * rD.z;
    precise float zb = rO.z + b * rD.z;
    precise float wl = min(za, zb) - kSlabMargin;
    precise float wh = max(za, zb) + kSlabMargin;
    int wLo = max(int(floor(max(wl, -1.0))), uClipLo.z);
    int wHi = min(int(floor(min(wh, kMaxPosition))), uClipHi.z - 1);
    cacheReset();
    Analysis outA = Analysis(kEmpty, 0u, lvExact[k], kNoLevel, 0u, 0u);
    const uint last = min(k, D);
    bool certain = true;
    for (uint j = lvExact[k]; j <= last; ++j) {
        gSteps += 2u;
        const uint n = lvNode[j];
        const uint ib = firstIntervalOf(n), ie = firstIntervalOf(n + 1u);
        const bool refinable = j == k && firstChildOf(n) != 0u;
        if (ib == ie) {
            if (certain) outA.exact = j + 1u;
            if (j == last) {
                outA.verdict = refinable ? kRefine : kEmpty;
                return outA;
            }
            continue;
        }
        uint lo = ib, hi = ie;
        while (lo < hi) {
            gSteps += 3u;
            const uint mid = lo + (hi - lo) / 2u;
            if (uGt(topRange(mid, R).y, wLo))
                hi = mid;
            else
                lo = mid + 1u;
        }
        if (lo == ie) return outA;
        uvec2 below = lo > ib ? topRange(lo - 1u, R) : uvec2(0u);
        const bool levelWalk = certain && R.z <= kLevelWalkRegion && R.w <= kLevelWalkRegion;
        uint touched = 0u;
        bool wildcard = false, shown = false, firstCovers = false;
        int nLo = kIntMax, nHi = kIntMin;
        for (uint i = lo; i < ie; ++i) {
            gSteps += 3u;
            if (uGt(below.x, wHi)) break;
            const uvec2 top = topRange(i, R);
            ++touched;
            const bool covers = !uGt(below.y, wLo) && uGt(top.x, wHi);
            if (touched == 1u) firstCovers = covers;
            const uint attr = interval[i].x;
            if (attr == kWildcard) {
                wildcard = true;
                if (shown) break;
                nLo = min(nLo, max(wLo, int(below.x)));  // below.x <= wHi here
                nHi = max(nHi, minTopMinus1(wHi, top.y));
            } else if (isBrickAttr(attr) || tfTexel[attr].w != 0.0) {
                shown = true;
                if (wildcard || !levelWalk || (touched == 1u && covers)) break;
            }
            below = top;
        }
        if (shown) {
            if (certain && touched == 1u && firstCovers && isBrickAttr(interval[lo].x)) {
                outA.verdict = kBrick;
                outA.attr = interval[lo].x;
            } else if (certain && touched == 1u && firstCovers && uMode != 0u) {
                outA.verdict = kCovered;
                outA.attr = interval[lo].x;
            } else {
                outA.verdict = kRefine;
                if (levelWalk && !wildcard) {
                    outA.walkLevel = j;
                    outA.walkLo = lo;
                    outA.walkHi = lo + touched - 1u;
                }
            }
            return outA;
        }
        if (!wildcard) return outA;
        const bool wildcardCovers = touched == 1u && firstCovers;
        certain = certain && touched == 1u && wildcardCovers;
        if (certain) outA.exact = j + 1u;
        if (j == last) {
            outA.verdict = refinable ? kRefine : kEmpty;
            return outA;
        }
        wLo = nLo;
        wHi = nHi;
    }
    return outA;
}

// --- Column walks -------------------------------------------------------------------
struct Frame {
    uint j, i, ib, ie;
    float p0, pb;
    uint known;
    bool hasKnown;
};
Frame st[kMaxLevels];
int sp;

// Opens level j of column (x, y) for the range [pa, pb).
void openLevel(uint j, float pa, float pb, uint D, uint j0, uvec2 span, uint x, uint y) {
    while (j <= D && firstIntervalOf(lvNode[j]) == firstIntervalOf(lvNode[j] + 1u)) {
        ++gSteps;
        ++j;
    }
    if (j > D) return;
    const uint n = lvNode[j];
    const uint ib = firstIntervalOf(n), ie = firstIntervalOf(n + 1u);
    const int s = clamp(slabAfter(2, pa), uClipLo.z, uClipHi.z - 1);
    uint lo = ib, hi = ie;
    if (j == j0 && span.x <= span.y) {
        lo = span.x;
        hi = span.y;
    }
    uint hiTop = 0u, loBottom = 0u;
    bool hiKnown = false, loKnown = false;
    while (lo < hi) {
        gSteps += 2u;
        const uint mid = lo + (hi - lo) / 2u;
        const uint top = topAt(mid, x, y);
        if (uGt(top, s)) {
            hi = mid;
            hiTop = top;
            hiKnown = true;
        } else {
            lo = mid + 1u;
            loBottom = top;
            loKnown = true;
        }
    }
    if (lo == ie) return;
    const bool up = rPos.z;
    st[++sp] = Frame(j, lo, ib, ie, pa, pb, up ? hiTop : loBottom, up ? hiKnown : loKnown);
}

// --- Brick intervals -----------------------------------------------------------------
uint poolIndex(uint e) {
    if (uBrickIndexBytes == 1u) return (brickPool[e >> 2] >> (8u * (e & 3u))) & 0xFFu;
    if (uBrickIndexBytes == 2u) return (brickPool[e >> 1] >> (16u * (e & 1u))) & 0xFFFFu;
    return brickPool[e];
}

// The piece [p0, p1) of column (x, y) inside brick interval `attr`, voxel by voxel, each
// with its palette index, as the dense DDA meets them (walkBrick of the CPU). It may stop
// on the budget at a voxel's entry: resuming there reopens the same interval and goes on
// with the next voxel. kGoOn, kFinished or kSuspended.
int walkBrick(uint attr, uint x, uint y, float p0, float p1) {
    const uint b = attr - kBrickAttr;
    const uvec4 dims = brickTable[2u * b];    // pool offset, w, h, depth
    const uvec4 place = brickTable[2u * b + 1u];  // z0, x0, y0
    const uint column = dims.x + (y - place.z) * dims.y + (x - place.y);
    const uint slice = dims.y * dims.z;
    int z = slabAfter(2, p0);
    float t = p0;
    for (;;) {
        if (suspendAt(t)) return kSuspended;
        gSteps += 2u;
        const float te = min(slabExit(2, z), p1);
        if (te > t && z >= int(place.x) && uint(z) - place.x < dims.w) {
            const uint i = poolIndex(column + (uint(z) - place.x) * slice);
            if (i < uPaletteCount && sinkAdd(i, tfTexel[i], t, te, kAxisVoxel, ivec3(int(x), int(y), z))) return kFinished;
        }
        if (te >= p1) return kGoOn;
        z += rPos.z ? 1 : -1;
        t = te;
    }
}

// The ray over [a, b) in region R, inside brick interval `attr` in every column of R: the
// voxel DDA over R × the brick's z range (brickDda of the CPU), the voxels as the dense
// DDA meets them. It may stop on the budget at a voxel's entry: resuming there reaches the
// same region and goes on. kGoOn, kFinished or kSuspended.
int brickDda(uint attr, uvec4 R, float a, float b) {
    const uint bi = attr - kBrickAttr;
    const uvec4 dims = brickTable[2u * bi];       // pool offset, w, h, depth
    const uvec4 place = brickTable[2u * bi + 1u];  // z0, x0, y0
    // The box spans the clip box's z: a voxel outside the brick's z range (only in a file
    // whose brick misses its interval's range) adds nothing, as in walkBrick.
    const ivec3 lo = ivec3(int(R.x), int(R.y), uClipLo.z);
    const ivec3 hi = ivec3(int(R.x + R.z), int(R.y + R.w), uClipHi.z);
    ivec3 p;
    vec3 next;
    for (int ax = 0; ax < 3; ++ax) {
        p[ax] = clamp(slabAfter(ax, a), lo[ax], hi[ax] - 1);
        next[ax] = slabExit(ax, p[ax]);
    }
    const uint slice = dims.y * dims.z;
    float t = a;
    for (;;) {
        if (suspendAt(t)) return kSuspended;
        gSteps += 2u;
        const float te = min(min(next.x, next.y), min(next.z, b));
        if (te > t && p.z >= int(place.x) && uint(p.z) - place.x < dims.w) {
            const uint i = poolIndex(dims.x + uint(p.z - int(place.x)) * slice + uint(p.y - int(place.z)) * dims.y +
                                     uint(p.x - int(place.y)));
            if (i < uPaletteCount && sinkAdd(i, tfTexel[i], t, te, kAxisVoxel, p)) return kFinished;
        }
        if (te >= b) return kGoOn;
        const int ax = next.x == te ? 0 : next.y == te ? 1 : 2;
        p[ax] += rPos[ax] ? 1 : -1;
        if (p[ax] < lo[ax] || p[ax] >= hi[ax]) return kGoOn;
        next[ax] = slabExit(ax, p[ax]);
        t = te;
    }
}

// Walks column (x, y) over [a, b): kGoOn, kFinished (the sink is done) or kSuspended.
int walkColumn(uint D, uint j0, uvec2 span, uint x, uint y, float a, float b) {
    sp = -1;
    cacheReset();
    const bool up = rPos.z;
    openLevel(j0, a, b, D, j0, span, x, y);
    while (sp >= 0) {
        // The top frame's piece starts where everything before it in the column is done.
        if (suspendAt(st[sp].p0)) return kSuspended;
        gSteps += 8u;
        const uint j = st[sp].j, i = st[sp].i;
        const float p0 = st[sp].p0, pb = st[sp].pb;
        float p1;
        bool lastPiece;
        if (up) {
            p1 = min(pb, planeT(2, int(st[sp].hasKnown ? st[sp].known : topAt(i, x, y))));
            lastPiece = !(p1 < pb) || i + 1u == st[sp].ie;
        } else {
            p1 = i > st[sp].ib ? min(pb, planeT(2, int(st[sp].hasKnown ? st[sp].known : topAt(i - 1u, x, y)))) : pb;
            lastPiece = !(p1 < pb) || i == st[sp].ib;
        }
        st[sp].hasKnown = false;
        if (lastPiece) {
            --sp;
        } else {
            st[sp].i = up ? i + 1u : i - 1u;
            st[sp].p0 = max(p0, p1);
        }
        if (!(p1 > p0)) continue;
        const uint attr = interval[i].x;
        if (isBrickAttr(attr)) {
            const int r = walkBrick(attr, x, y, p0, p1);
            if (r != kGoOn) return r;
        } else if (attr != kWildcard) {
            if (sinkAdd(attr, tfTexel[attr], p0, p1, kAxisColumn, ivec3(int(x), int(y), 0))) return kFinished;
        } else if (j < D && sp + 1 < int(kMaxLevels)) {
            openLevel(j + 1u, p0, p1, D, j0, span, x, y);
        }
    }
    return kGoOn;
}

// Fills lv[d + 1 ..] with the real nodes below lv[d] that contain column (x, y); returns
// the depth of the leaf reached.
uint pathToLeaf(uint d, uint x, uint y) {
    for (; d + 1u < kMaxLevels; ++d) {
        ++gSteps;
        const uint c = firstChildOf(lvNode[d]);
        if (c == 0u) break;
        const uint ci = childIndexOf(lvRect[d], x, y);
        lvRect[d + 1u] = childRect(lvRect[d], ci);
        lvNode[d + 1u] = c + ci;
    }
    return d;
}

int walkColumns(uint k, uint D, uint j0, uvec2 span, float a, float b) {
    const uvec4 R = lvRect[k];
    // A region above the leaves is walked with each column's own path below it.
    const bool ownPaths = k == D && firstChildOf(lvNode[k]) != 0u;
    const int rx0 = int(R.x), ry0 = int(R.y), rx1 = int(R.x + R.z), ry1 = int(R.y + R.w);
    ivec2 c = ivec2(clamp(slabAfter(0, a), rx0, rx1 - 1), clamp(slabAfter(1, a), ry0, ry1 - 1));
    float t = a;
    for (;;) {
        if (suspendAt(t)) return kSuspended;
        gSteps += 2u;
        const float ex = slabExit(0, c.x), ey = slabExit(1, c.y);
        const float te = min(min(ex, ey), b);
        if (te > t) {
            const uint cx = uint(c.x), cy = uint(c.y);
            const uint Dc = ownPaths ? pathToLeaf(k, cx, cy) : D;
            const int r = walkColumn(Dc, j0, span, cx, cy, t, te);
            if (r != kGoOn) return r;
        }
        if (te >= b) return kGoOn;
        const int axis = ex == te ? 0 : 1;
        c[axis] += rPos[axis] ? 1 : -1;
        if (c.x < rx0 || c.x >= rx1 || c.y < ry0 || c.y >= ry1) return kGoOn;
        t = te;
    }
}

// --- The traversal --------------------------------------------------------------------
bool insideRect(uvec4 R, float at) {
    return insideAfter(0, int(R.x), int(R.x + R.z), at) && insideAfter(1, int(R.y), int(R.y + R.w), at);
}

// Level k + 1 := the child of lv[k] that holds the ray just after t.
void descend(inout uint k, inout uint D, float t) {
    const uvec4 P = lvRect[k];
    uint ix = 0u, iy = 0u;
    if (P.z > 1u) {
        const float tx = planeT(0, int(P.x + lowHalf(P.z)));
        ix = (rPos.x ? tx <= t : tx > t) ? 1u : 0u;
    }
    if (P.w > 1u) {
        const float ty = planeT(1, int(P.y + lowHalf(P.w)));
        iy = (rPos.y ? ty <= t : ty > t) ? 1u : 0u;
    }
    const uint ci = iy * (P.z > 1u ? 2u : 1u) + ix;
    lvRect[k + 1u] = childRect(P, ci);
    const uint firstChild = firstChildOf(lvNode[k]);
    if (k == D && firstChild != 0u) {
        lvNode[k + 1u] = firstChild + ci;
        D = k + 1u;
    } else {
        lvNode[k + 1u] = lvNode[k];
    }
    lvExact[k + 1u] = lvChildExact[k];
    ++k;
}

// Casts the ray over [tIn, tOut); true when it stopped on the budget at gResumeAt.
bool castRay(float tIn, float tOut) {
    for (uint i = 0u; i < kMaxLevels; ++i) {
        lvNode[i] = 0u;
        lvExact[i] = 0u;
        lvChildExact[i] = 0u;
    }
    lvRect[0] = uvec4(0u, 0u, uDims.x, uDims.y);
    uint k = 0u, D = 0u;
    float t = tIn;
    // The entry column first, exactly.
    {
        const uint cx = uint(clamp(slabAfter(0, t), 0, int(uDims.x) - 1));
        const uint cy = uint(clamp(slabAfter(1, t), 0, int(uDims.y) - 1));
        const uint d = pathToLeaf(0u, cx, cy);
        const float tc = min(min(slabExit(0, int(cx)), slabExit(1, int(cy))), tOut);
        const int r = walkColumn(d, 0u, uvec2(1u, 0u), cx, cy, t, tc);
        if (r != kGoOn) return r == kSuspended;
        t = tc;
        if (!(t < tOut)) return false;
    }
    for (;;) {
        if (suspendAt(t)) return true;
        gSteps += 2u;
        const uvec4 R = lvRect[k];
        const float tExit = min(min(rangeExit(0, int(R.x), int(R.x + R.z)), rangeExit(1, int(R.y), int(R.y + R.w))), tOut);
        const Analysis an = analyse(k, D, t, tExit);
        lvChildExact[k] = an.exact;
        if (an.verdict == kRefine) {
            const bool levelWalk = an.walkLevel != kNoLevel && R.z <= kLevelWalkRegion && R.w <= kLevelWalkRegion;
            const bool small = R.z <= kColumnRegion && R.w <= kColumnRegion;
            if (!levelWalk && !small && k + 1u < kMaxLevels) {
                descend(k, D, t);
                continue;
            }
            uvec2 span = uvec2(1u, 0u);
            uint j0 = an.exact;
            if (levelWalk) {
                j0 = an.walkLevel;
                span = uvec2(an.walkLo, an.walkHi);
            }
            const int r = walkColumns(k, D, j0, span, t, tExit);
            if (r != kGoOn) return r == kSuspended;
        } else if (an.verdict == kCovered) {
            if (sinkAdd(an.attr, tfTexel[an.attr], t, tExit, kAxisNone, ivec3(0))) return false;
        } else if (an.verdict == kBrick) {
            const int r = brickDda(an.attr, R, t, tExit);
            if (r != kGoOn) return r == kSuspended;
        }
        t = tExit;
        if (!(t < tOut)) return false;
        while (k > 0u && !insideRect(lvRect[k], t)) {
            ++gSteps;
            --k;
        }
        D = min(D, k);
        if (!insideRect(lvRect[k], t) || k + 1u >= kMaxLevels) return false;
        descend(k, D, t);
    }
}

void main() {
    uint pixel;  // in the band
    if (uPass == 0u) {
        if (gl_GlobalInvocationID.x >= uSize.x || gl_GlobalInvocationID.y >= uBandRows) return;
        pixel = gl_GlobalInvocationID.y * uSize.x + gl_GlobalInvocationID.x;
    } else {
        const uint i = (gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * 64u + gl_LocalInvocationIndex;
        if (i >= uResumeCount) return;
        pixel = resumeIn[i];
    }
    const ivec2 px = ivec2(int(pixel % uSize.x), int(uBandY0 + pixel / uSize.x));
    makeRayAt(px);
    const vec2 rr = clipRange();
    gFrom = rr.x;
    if (uPass != 0u) {
        const RayState s = rayState[pixel];
        sC = s.colourTau.rgb;
        sTau = s.colourTau.w;
        sT0 = s.times.x;
        sT1 = s.times.y;
        sDepth = s.times.z;
        gFrom = s.times.w;
        sKey = s.key;
        if (sKey != kNoKey) {
            sRgb = tfTexel[sKey].rgb;
            sK = tfTexel[sKey].w;
        }
    }
    if (gFrom < rr.y && castRay(gFrom, rr.y)) {
        rayState[pixel] = RayState(vec4(sC, sTau), vec4(sT0, sT1, sDepth, gResumeAt), sKey);
        resumeOut[atomicAdd(resumeCount, 1u)] = pixel;
        return;
    }
    sinkFinish(px);
}
