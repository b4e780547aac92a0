// QuadStack GL — random access to one height of a heightfield record (qs/codec.h
// heightfieldSample; the block codec after qs/detail/block_codec.h blockSample and
// format-spec/codec-block.md), on the heightfield data section as a uint[] buffer. Bit
// offsets are kept as (word, bit) pairs in 32-bit arithmetic: the block codec is laid out
// so that no 64-bit integer is needed.

layout(std430, binding = 3) readonly buffer Heightfields { uvec4 hfRecord[]; };  // codec|depth|param|flags, base, offset lo, hi
layout(std430, binding = 4) readonly buffer HeightfieldData { uint hdata[]; };

uint hfCodec(uvec4 rec) { return rec.x & 0xFFu; }
uint hfDepth(uvec4 rec) { return (rec.x >> 8) & 0xFFu; }
uint hfParam(uvec4 rec) { return (rec.x >> 16) & 0xFFu; }
uint hfRecordBase(uvec4 rec) { return rec.y; }
uint hfPayloadWord(uvec4 rec) { return (rec.z >> 2) | (rec.w << 30); }

uint lowMask(uint n) { return n >= 32u ? 0xFFFFFFFFu : (1u << n) - 1u; }

// Bits [bit, bit + n) (n <= 32) of the LSB-first stream that starts at word w0.
uint readField(uint w0, uint bit, uint n) {
    const uint w = w0 + (bit >> 5), b = bit & 31u;
    uint v = hdata[w] >> b;
    if (b != 0u && b + n > 32u) v |= hdata[w + 1u] << (32u - b);
    return v & lowMask(n);
}
// The same at bit index · width (index · width may exceed 32 bits).
uint readIndexed(uint w0, uint index, uint width) {
    uint hi, lo;
    umulExtended(index, width, hi, lo);
    return readField(w0 + ((hi << 27) | (lo >> 5)), lo & 31u, width);
}

uint morton4(uint u, uint v) {
    uint x = (u | (u << 2)) & 0x33u;
    x = (x | (x << 1)) & 0x55u;
    uint y = (v | (v << 2)) & 0x33u;
    y = (y | (y << 1)) & 0x55u;
    return x | (y << 1);
}

uint blockRank(uint u, uint v, uint pw, uint ph, uint p) {
    int rank = 0, ox = 0, oy = 0;
    for (int l = int(p) - 1; l >= 0; --l) {
        const int s = 1 << l;
        const int a = int(u >> l) & 1, b = int(v >> l) & 1;
        if (b != 0) rank += clamp(int(ph) - oy, 0, s) * clamp(int(pw) - ox, 0, 2 * s);
        if (a != 0) rank += clamp(int(pw) - ox, 0, s) * clamp(int(ph) - oy - b * s, 0, s);
        ox += a * s;
        oy += b * s;
    }
    return uint(rank);
}

uint blockSample(uvec4 rec, uint pw0, uint w, uint lx, uint ly) {
    const uint word0 = hdata[pw0];
    const uint baseBits = word0 & 63u, widthBits = (word0 >> 6) & 7u, groupLog2 = (word0 >> 13) & 7u;
    const uint hasAnchors = (word0 >> 16) & 1u, quantized = (word0 >> 17) & 1u;
    const uint strides = hdata[pw0 + 4u];
    const uint groupStride = strides & 0xFFFFu, D = strides >> 16;
    const uint p = hfParam(rec), B = 1u << p;
    const uint bx = lx >> p, by = ly >> p, u = lx & (B - 1u), v = ly & (B - 1u);
    const uint recWord = 5u + 2u * quantized + by * hdata[pw0 + 3u] + (bx >> groupLog2) * groupStride;
    const uint groupOffset = hdata[pw0 + recWord];
    // The descriptor [width | mode | base | prefix], read field by field.
    const uint descBit = (bx & ((1u << groupLog2) - 1u)) * D;
    const uint dw = pw0 + recWord + 1u;
    const uint width = readField(dw, descBit, widthBits);
    const uint mode = readField(dw, descBit + widthBits, hasAnchors);
    const uint base = readField(dw, descBit + widthBits + hasAnchors, baseBits);
    const uint prefix = readField(dw, descBit + widthBits + hasAnchors + baseBits, D - widthBits - hasAnchors - baseBits);
    const uint pw = min(B, w - bx * B), ph = min(B, hdata[pw0 + 1u] - by * B);
    const uint idx = (pw == B && ph == B) ? morton4(u, v) : blockRank(u, v, pw, ph, p);
    uint code = hfRecordBase(rec) + readField(pw0 + groupOffset, B * ph * prefix + idx * width, width);
    if (hasAnchors != 0u) {
        const uint bw = (w >> p) + ((w & (B - 1u)) != 0u ? 1u : 0u);
        const uint aw = pw0 + hdata[pw0 + 2u];
        const uint a0 = by * (bw + 1u) + bx, a1 = a0 + bw + 1u;
        const uint a00 = readIndexed(aw, a0, baseBits), a10 = readIndexed(aw, a0 + 1u, baseBits);
        const uint a01 = readIndexed(aw, a1, baseBits), a11 = readIndexed(aw, a1 + 1u, baseBits);
        const uint sum = a00 * (B - u) * (B - v) + a10 * u * (B - v) + a01 * (B - u) * v + a11 * u * v;
        const uint pred = (sum + (1u << (2u * p - 1u))) >> (2u * p);
        const uint sel = 0u - mode;
        code += (pred & sel) + (base ^ sel) + mode;
    } else {
        code += base;
    }
    if (quantized != 0u) {
        uint hi, lo;
        umulExtended(code, hdata[pw0 + 5u], hi, lo);
        const uint top = hdata[pw0 + 6u];
        return hi != 0u ? top : min(lo, top);
    }
    return code;
}

// The height at local column (lx, ly) of record `rec` whose domain is w columns wide.
uint heightfieldSample(uvec4 rec, uint w, uint lx, uint ly) {
    const uint codec = hfCodec(rec);
    if (codec == 1u) return hfRecordBase(rec);
    const uint pw0 = hfPayloadWord(rec);
    const uint i = ly * w + lx;
    if (codec == 2u) return hfRecordBase(rec) + ((hdata[pw0 + (i >> 1)] >> (16u * (i & 1u))) & 0xFFFFu);
    if (codec == 3u) return hdata[pw0 + i];
    return blockSample(rec, pw0, w, lx, ly);
}
