// QuadStack GL — the QuadStack ray caster (paper §6.2, §7.1) on the file's sections as
// shader storage buffers: the port of libqs/src/render_quadstack.cpp, the traversal that
// qs/render.h ("The QuadStack traversal") writes down. Per ray a fixed path of levels and
// a fixed stack of column frames, no recursion; 32-bit integers throughout (slab indices
// are int: dimensions below 2^31).

layout(std430, binding = 1) readonly buffer Tree { uvec2 treeNode[]; };      // firstChild, firstInterval
layout(std430, binding = 2) readonly buffer Gstacks { uvec2 interval[]; };  // attr, top
layout(std430, binding = 5) readonly buffer Mips { uint mips[]; };          // the MIPS section

uniform uvec3 uDims;  // w, h, d (voxels)

const uint kMaxLevels = 34u;
const uint kColumnRegion = 4u;
const uint kLevelWalkRegion = 16u;
const uint kNoLevel = 0xFFFFFFFFu;
const float kSlabMargin = 1.0 / 64.0;
const uint kWildcard = 0xFFFFFFFFu;
const uint kInlineTop = 0x80000000u;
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

uint firstChildOf(uint n) { return treeNode[n].x; }
uint firstIntervalOf(uint n) { return treeNode[n].y; }

// --- The path of levels -------------------------------------------------------------
uvec4 lvRect[kMaxLevels];  // x0, y0, w, h
uint lvNode[kMaxLevels];
uint lvExact[kMaxLevels];
uint lvChildExact[kMaxLevels];

uvec4 childRect(uvec4 r, uint i) {
    const uint wl = r.z > 1u ? (r.z + 1u) / 2u : r.z;
    const uint hl = r.w > 1u ? (r.w + 1u) / 2u : r.w;
    const uint nx = r.z > 1u ? 2u : 1u;
    const uint ix = i % nx, iy = i / nx;
    return uvec4(r.x + (ix != 0u ? wl : 0u), r.y + (iy != 0u ? hl : 0u), ix != 0u ? r.z - wl : wl, iy != 0u ? r.w - hl : hl);
}
uint childIndexOf(uvec4 r, uint x, uint y) {
    const uint nx = r.z > 1u ? 2u : 1u;
    const uint ix = r.z > 1u && x - r.x >= (r.z + 1u) / 2u ? 1u : 0u;
    const uint iy = r.w > 1u && y - r.y >= (r.w + 1u) / 2u ? 1u : 0u;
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
const uint kEmpty = 0u, kCovered = 1u, kRefine = 2u;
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
    int wHi = min(int(floor(min(wh, 2e9))), uClipHi.z - 1);
    cacheReset();
    Analysis outA = Analysis(kEmpty, 0u, lvExact[k], kNoLevel, 0u, 0u);
    const uint last = min(k, D);
    bool certain = true;
    for (uint j = lvExact[k]; j <= last; ++j) {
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
            } else if (tfTexel[attr].w != 0.0) {
                shown = true;
                if (wildcard || !levelWalk || (touched == 1u && covers)) break;
            }
            below = top;
        }
        if (shown) {
            if (certain && touched == 1u && firstCovers && uMode != 0u) {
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
    while (j <= D && firstIntervalOf(lvNode[j]) == firstIntervalOf(lvNode[j] + 1u)) ++j;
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

bool walkColumn(uint D, uint j0, uvec2 span, uint x, uint y, float a, float b) {
    sp = -1;
    cacheReset();
    const bool up = rPos.z;
    openLevel(j0, a, b, D, j0, span, x, y);
    while (sp >= 0) {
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
        if (attr != kWildcard) {
            if (sinkAdd(attr, tfTexel[attr], p0, p1, kAxisColumn, ivec3(int(x), int(y), 0))) return true;
        } else if (j < D && sp + 1 < int(kMaxLevels)) {
            openLevel(j + 1u, p0, p1, D, j0, span, x, y);
        }
    }
    return false;
}

bool walkColumns(uint k, uint D, uint j0, uvec2 span, float a, float b) {
    const uvec4 R = lvRect[k];
    const int rx0 = int(R.x), ry0 = int(R.y), rx1 = int(R.x + R.z), ry1 = int(R.y + R.w);
    ivec2 c = ivec2(clamp(slabAfter(0, a), rx0, rx1 - 1), clamp(slabAfter(1, a), ry0, ry1 - 1));
    float t = a;
    for (;;) {
        const float ex = slabExit(0, c.x), ey = slabExit(1, c.y);
        const float te = min(min(ex, ey), b);
        if (te > t && walkColumn(D, j0, span, uint(c.x), uint(c.y), t, te)) return true;
        if (te >= b) return false;
        const int axis = ex == te ? 0 : 1;
        c[axis] += rPos[axis] ? 1 : -1;
        if (c.x < rx0 || c.x >= rx1 || c.y < ry0 || c.y >= ry1) return false;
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
        const float tx = planeT(0, int(P.x + (P.z + 1u) / 2u));
        ix = (rPos.x ? tx <= t : tx > t) ? 1u : 0u;
    }
    if (P.w > 1u) {
        const float ty = planeT(1, int(P.y + (P.w + 1u) / 2u));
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

void castRay(float tIn, float tOut) {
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
        uint d = 0u;
        for (; d + 1u < kMaxLevels; ++d) {
            const uint c = firstChildOf(lvNode[d]);
            if (c == 0u) break;
            const uint ci = childIndexOf(lvRect[d], cx, cy);
            lvRect[d + 1u] = childRect(lvRect[d], ci);
            lvNode[d + 1u] = c + ci;
        }
        const float tc = min(min(slabExit(0, int(cx)), slabExit(1, int(cy))), tOut);
        if (walkColumn(d, 0u, uvec2(1u, 0u), cx, cy, t, tc)) return;
        t = tc;
        if (!(t < tOut)) return;
    }
    for (;;) {
        const uvec4 R = lvRect[k];
        const float tExit = min(min(rangeExit(0, int(R.x), int(R.x + R.z)), rangeExit(1, int(R.y), int(R.y + R.w))), tOut);
        const Analysis an = analyse(k, D, t, tExit);
        lvChildExact[k] = an.exact;
        if (an.verdict == kRefine) {
            const bool levelWalk = an.walkLevel != kNoLevel && R.z <= kLevelWalkRegion && R.w <= kLevelWalkRegion;
            const bool realChildren = k == D && firstChildOf(lvNode[k]) != 0u;
            const bool small = R.z <= kColumnRegion && R.w <= kColumnRegion;
            if (!levelWalk && (!small || realChildren) && k + 1u < kMaxLevels && (R.z > 1u || R.w > 1u)) {
                descend(k, D, t);
                continue;
            }
            uvec2 span = uvec2(1u, 0u);
            uint j0 = an.exact;
            if (levelWalk) {
                j0 = an.walkLevel;
                span = uvec2(an.walkLo, an.walkHi);
            }
            if (walkColumns(k, D, j0, span, t, tExit)) return;
        } else if (an.verdict == kCovered) {
            if (sinkAdd(an.attr, tfTexel[an.attr], t, tExit, kAxisNone, ivec3(0))) return;
        }
        t = tExit;
        if (!(t < tOut)) return;
        while (k > 0u && !insideRect(lvRect[k], t)) --k;
        D = min(D, k);
        if (!insideRect(lvRect[k], t) || k + 1u >= kMaxLevels) return;
        descend(k, D, t);
    }
}

void main() {
    ivec2 px;
    if (!makeRay(px)) return;
    const vec2 rr = clipRange();
    if (rr.x < rr.y) castRay(rr.x, rr.y);
    sinkFinish(px);
}
