// QuadStack — the brick codec (qs/detail/brick_codec.h; normative description:
// format-spec/codec-brick.md): 4 × 4 × 4 blocks after Guthe & Goesele (VMV 2016), as the
// QuadStack paper §7.2 describes them.
#include "qs/detail/brick_codec.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <new>

#include "qs/detail/bytes.h"
#include "qs/detail/parallel.h"

namespace qs::detail::brick {
namespace {

inline uint32_t bitWidth(uint64_t v) { return v ? 64u - uint32_t(__builtin_clzll(v)) : 0u; }
inline uint64_t align8(uint64_t v) { return (v + 7) & ~uint64_t(7); }
template <typename T>
inline T loadLe(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}
inline uint64_t loadOffset(const uint8_t* p, uint32_t bytes) { return bytes == 4 ? loadLe<uint32_t>(p) : loadLe<uint64_t>(p); }
inline void storeOffset(uint8_t* p, uint64_t v, uint32_t bytes) { std::memcpy(p, &v, bytes); }
std::string hex(uint8_t v) {
    static const char* k = "0123456789abcdef";
    return {'0', 'x', k[v >> 4], k[v & 15]};
}

// Haar detail width tables: level-1/2 details of values in [0, M] lie in [−4M, 4M], so
// the widest zigzag code needs 8A + 3 bits.
constexpr uint32_t kHaarWidths[3][8] = {
    {0, 1, 2, 3, 4, 6, 8, 11},     // u8
    {0, 1, 2, 3, 5, 8, 12, 19},    // u16
    {0, 1, 2, 4, 8, 16, 24, 35},   // u32
};
inline uint32_t typeIndex(AttrType t) { return t == AttrType::kU8 ? 0 : t == AttrType::kU16 ? 1 : 2; }

inline uint64_t zigzag(int64_t v) { return (uint64_t(v) << 1) ^ uint64_t(v >> 63); }
inline int64_t unzigzag(uint64_t u) { return int64_t(u >> 1) ^ -int64_t(u & 1); }

// Bit field of width k (<= 57) at bit position pos.
inline uint64_t readBits(const uint8_t* p, uint64_t pos, uint32_t k) {
    const uint64_t word = loadLe<uint64_t>(p + (pos >> 3)) >> (pos & 7);
    return k == 0 ? 0 : word & (~uint64_t(0) >> (64 - k));
}

class BitWriter {
public:
    explicit BitWriter(std::vector<uint8_t>& out) : mOut(out) {}
    void put(uint64_t v, uint32_t k) {
        for (uint32_t i = 0; i < k; ++i) {
            if (mBit == 0) mOut.push_back(0);
            mOut.back() |= uint8_t(((v >> i) & 1u) << mBit);
            mBit = (mBit + 1) & 7;
        }
    }

private:
    std::vector<uint8_t>& mOut;
    uint32_t mBit = 0;
};

void putValue(std::vector<uint8_t>& out, uint64_t v, size_t bytes) {
    for (size_t i = 0; i < bytes; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
uint64_t getValue(const uint8_t* p, size_t bytes) {
    uint64_t v = 0;
    for (size_t i = 0; i < bytes; ++i) v |= uint64_t(p[i]) << (8 * i);
    return v;
}
int64_t getSigned(const uint8_t* p, size_t bytes) {
    const uint64_t v = getValue(p, bytes);
    const uint32_t shift = uint32_t(64 - 8 * bytes);
    return int64_t(v << shift) >> shift;
}

// One lifting pass per axis over a 2×2×2 cell (index z*4 + y*2 + x), in the order of
// `strides`; step(low, high) transforms one pair in place.
template <typename Step>
void lift8(const int64_t (&in)[8], int64_t (&out)[8], std::initializer_list<int> strides, Step step) {
    for (int i = 0; i < 8; ++i) out[i] = in[i];
    for (int stride : strides)
        for (int i = 0; i < 8; ++i)
            if (!(i & stride)) step(out[i], out[i + stride]);
}
// S-transform of a cell: in[z*4 + y*2 + x] -> out[hz*4 + hy*2 + hx] (out[0] the low).
void forward8(const int64_t (&in)[8], int64_t (&out)[8]) {
    lift8(in, out, {1, 2, 4}, [](int64_t& a, int64_t& b) {
        const int64_t h = a - b;
        a = b + (h >> 1);
        b = h;
    });
}
void inverse8(const int64_t (&in)[8], int64_t (&out)[8]) {
    lift8(in, out, {4, 2, 1}, [](int64_t& l, int64_t& h) {
        const int64_t b = l - (h >> 1);
        l = h + b;
        h = b;
    });
}

// Block value index of voxel d (z*4 + y*2 + x) of 2×2×2 cell c (same order).
inline uint32_t cellVoxel(uint32_t c, uint32_t d) {
    const uint32_t x = 2 * (c & 1) + (d & 1), y = 2 * ((c >> 1) & 1) + ((d >> 1) & 1), z = 2 * (c >> 2) + (d >> 2);
    return x + 4 * y + 16 * z;
}

struct Haar {
    int64_t dc;
    int64_t level2[7];     // sub-bands 1..7 of the cell averages
    int64_t level1[8][7];  // per cell, sub-bands 1..7
};

Haar haarForward(const uint32_t (&v)[kBlockVoxels]) {
    Haar r;
    int64_t lows[8];
    for (uint32_t c = 0; c < 8; ++c) {
        int64_t in[8], out[8];
        for (uint32_t d = 0; d < 8; ++d) in[d] = v[cellVoxel(c, d)];
        forward8(in, out);
        lows[c] = out[0];
        for (int s = 1; s < 8; ++s) r.level1[c][s - 1] = out[s];
    }
    int64_t out[8];
    forward8(lows, out);
    r.dc = out[0];
    for (int s = 1; s < 8; ++s) r.level2[s - 1] = out[s];
    return r;
}

uint32_t haarCode(AttrType t, uint32_t needBits) {
    const uint32_t* w = kHaarWidths[typeIndex(t)];
    uint32_t c = 0;
    while (w[c] < needBits) ++c;
    return c;
}

struct Plane {
    int64_t base, gx, gy, gz;
    uint32_t k;
};

// Least-squares plane with rounded slopes; false when a slope or the base does not fit
// its field or the residuals need more than 8A bits.
bool fitPlane(const uint32_t (&v)[kBlockVoxels], AttrType t, Plane& p) {
    // Σ (2c − 3) v over the block per axis; the least-squares slope is that / 160.
    int64_t sx = 0, sy = 0, sz = 0;
    for (uint32_t i = 0; i < kBlockVoxels; ++i) {
        sx += (2 * int64_t(i & 3) - 3) * int64_t(v[i]);
        sy += (2 * int64_t((i >> 2) & 3) - 3) * int64_t(v[i]);
        sz += (2 * int64_t(i >> 4) - 3) * int64_t(v[i]);
    }
    p.gx = std::llround(double(sx) / 160.0);
    p.gy = std::llround(double(sy) / 160.0);
    p.gz = std::llround(double(sz) / 160.0);
    const size_t a = attrBytes(t);
    const int64_t slopeMax = (int64_t(1) << (8 * a - 1)) - 1;
    for (int64_t g : {p.gx, p.gy, p.gz})
        if (g < -slopeMax - 1 || g > slopeMax) return false;
    if (p.gx == 0 && p.gy == 0 && p.gz == 0) return false;  // min delta is smaller
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (uint32_t i = 0; i < kBlockVoxels; ++i) {
        const int64_t q = int64_t(v[i]) - p.gx * int64_t(i & 3) - p.gy * int64_t((i >> 2) & 3) - p.gz * int64_t(i >> 4);
        lo = std::min(lo, q), hi = std::max(hi, q);
    }
    const int64_t baseMax = a == 4 ? INT64_MAX : (int64_t(1) << (16 * a - 1)) - 1;
    if (lo < -baseMax - 1 || lo > baseMax) return false;
    p.base = lo;
    p.k = bitWidth(uint64_t(hi - lo));
    return p.k <= 8 * a;
}

// The plane's prediction at value i; wrapping (unsigned) arithmetic, so that a damaged
// payload gives a wrong value, never undefined behaviour.
inline uint64_t planeAt(const uint8_t* payload, size_t a, uint32_t i) {
    const uint64_t base = uint64_t(getSigned(payload, 2 * a));
    const uint64_t gx = uint64_t(getSigned(payload + 2 * a, a)), gy = uint64_t(getSigned(payload + 3 * a, a)),
                   gz = uint64_t(getSigned(payload + 4 * a, a));
    return base + gx * (i & 3) + gy * ((i >> 2) & 3) + gz * (i >> 4);
}

SizeTable makeSizeTable(AttrType t) {
    SizeTable s;
    const uint32_t a = uint32_t(attrBytes(t));
    for (uint32_t h = 0; h < 256; ++h) {
        const uint32_t p = paramOf(uint8_t(h));
        uint32_t size = kInvalidSize;
        switch (modeOf(uint8_t(h))) {
            case Mode::kConstant: size = p < kInlineConstants ? 0 : a; break;
            case Mode::kMinDelta: size = (p >= 1 && p <= 8 * a) ? a + 8 * p : kInvalidSize; break;
            case Mode::kGradient: size = p <= 8 * a ? 5 * a + 8 * p : kInvalidSize; break;
            case Mode::kHaar: size = a + (7 * haarWidth(t, p & 7) + 56 * haarWidth(t, p >> 3) + 7) / 8; break;
        }
        s.size[h] = uint16_t(size);
    }
    return s;
}

}  // namespace

uint32_t haarWidth(AttrType type, uint32_t code) { return kHaarWidths[typeIndex(type)][code & 7]; }

const SizeTable& sizeTable(AttrType type) {
    static const SizeTable kTables[3] = {makeSizeTable(AttrType::kU8), makeSizeTable(AttrType::kU16),
                                         makeSizeTable(AttrType::kU32)};
    return kTables[typeIndex(type)];
}

uint8_t encodeBlock(const uint32_t (&v)[kBlockVoxels], AttrType t, std::vector<uint8_t>& out) {
    const size_t a = attrBytes(t);
    const auto [mn, mx] = std::minmax_element(v, v + kBlockVoxels);
    if (*mn == *mx) {
        if (*mn < kInlineConstants) return makeHeader(Mode::kConstant, *mn);
        putValue(out, *mn, a);
        return makeHeader(Mode::kConstant, kInlineConstants);
    }
    const uint32_t kMin = bitWidth(uint64_t(*mx - *mn));
    uint64_t best = a + 8 * kMin;
    Mode mode = Mode::kMinDelta;
    Plane plane{};
    if (fitPlane(v, t, plane) && 5 * a + 8 * plane.k < best) {
        best = 5 * a + 8 * plane.k;
        mode = Mode::kGradient;
    }
    const Haar haar = haarForward(v);
    uint32_t need1 = 0, need2 = 0;
    for (const auto& cell : haar.level1)
        for (int64_t d : cell) need1 = std::max(need1, bitWidth(zigzag(d)));
    for (int64_t d : haar.level2) need2 = std::max(need2, bitWidth(zigzag(d)));
    const uint32_t c1 = haarCode(t, need1), c2 = haarCode(t, need2);
    const uint32_t w1 = haarWidth(t, c1), w2 = haarWidth(t, c2);
    if (a + (7 * w2 + 56 * w1 + 7) / 8 < best) mode = Mode::kHaar;

    BitWriter bits(out);
    switch (mode) {
        case Mode::kMinDelta:
            putValue(out, *mn, a);
            for (uint32_t i = 0; i < kBlockVoxels; ++i) bits.put(v[i] - *mn, kMin);
            return makeHeader(mode, kMin);
        case Mode::kGradient:
            putValue(out, uint64_t(plane.base), 2 * a);
            for (int64_t g : {plane.gx, plane.gy, plane.gz}) putValue(out, uint64_t(g), a);
            for (uint32_t i = 0; i < kBlockVoxels; ++i) {
                const int64_t pred = plane.base + plane.gx * int64_t(i & 3) + plane.gy * int64_t((i >> 2) & 3) +
                                     plane.gz * int64_t(i >> 4);
                bits.put(uint64_t(int64_t(v[i]) - pred), plane.k);
            }
            return makeHeader(mode, plane.k);
        default:
            putValue(out, uint64_t(haar.dc), a);
            for (int64_t d : haar.level2) bits.put(zigzag(d), w2);
            for (const auto& cell : haar.level1)
                for (int64_t d : cell) bits.put(zigzag(d), w1);
            return makeHeader(Mode::kHaar, c1 << 3 | c2);
    }
}

void decodeBlock(uint8_t header, const uint8_t* p, AttrType t, uint32_t (&v)[kBlockVoxels]) {
    const size_t a = attrBytes(t);
    const uint32_t param = paramOf(header);
    switch (modeOf(header)) {
        case Mode::kConstant: {
            const uint32_t c = param < kInlineConstants ? param : uint32_t(getValue(p, a));
            std::fill(v, v + kBlockVoxels, c);
            return;
        }
        case Mode::kMinDelta: {
            const uint32_t mn = uint32_t(getValue(p, a));
            for (uint32_t i = 0; i < kBlockVoxels; ++i) v[i] = mn + uint32_t(readBits(p + a, uint64_t(i) * param, param));
            return;
        }
        case Mode::kGradient:
            for (uint32_t i = 0; i < kBlockVoxels; ++i)
                v[i] = uint32_t(planeAt(p, a, i) + readBits(p + 5 * a, uint64_t(i) * param, param));
            return;
        case Mode::kHaar: {
            const uint32_t w1 = haarWidth(t, param >> 3), w2 = haarWidth(t, param & 7);
            const uint8_t* bits = p + a;
            int64_t c[8], lows[8];
            c[0] = int64_t(getValue(p, a));
            for (uint32_t s = 1; s < 8; ++s) c[s] = unzigzag(readBits(bits, uint64_t(s - 1) * w2, w2));
            inverse8(c, lows);
            for (uint32_t cell = 0; cell < 8; ++cell) {
                int64_t in[8], out[8];
                in[0] = lows[cell];
                for (uint32_t s = 1; s < 8; ++s)
                    in[s] = unzigzag(readBits(bits, 7 * uint64_t(w2) + (uint64_t(cell) * 7 + s - 1) * w1, w1));
                inverse8(in, out);
                for (uint32_t d = 0; d < 8; ++d) v[cellVoxel(cell, d)] = uint32_t(out[d]);
            }
            return;
        }
    }
}

uint32_t sampleBlock(uint8_t header, const uint8_t* p, AttrType t, uint32_t i) {
    const size_t a = attrBytes(t);
    const uint32_t param = paramOf(header);
    switch (modeOf(header)) {
        case Mode::kConstant: return param < kInlineConstants ? param : uint32_t(getValue(p, a));
        case Mode::kMinDelta: return uint32_t(getValue(p, a)) + uint32_t(readBits(p + a, uint64_t(i) * param, param));
        case Mode::kGradient: return uint32_t(planeAt(p, a, i) + readBits(p + 5 * a, uint64_t(i) * param, param));
        case Mode::kHaar: {
            const uint32_t w1 = haarWidth(t, param >> 3), w2 = haarWidth(t, param & 7);
            const uint8_t* bits = p + a;
            const uint32_t x = i & 3, y = (i >> 2) & 3, z = i >> 4;
            const uint32_t cell = (x >> 1) | (y >> 1) << 1 | (z >> 1) << 2;
            const uint32_t d = (x & 1) | (y & 1) << 1 | (z & 1) << 2;
            int64_t c[8], lows[8], out[8];
            c[0] = int64_t(getValue(p, a));
            for (uint32_t s = 1; s < 8; ++s) c[s] = unzigzag(readBits(bits, uint64_t(s - 1) * w2, w2));
            inverse8(c, lows);
            c[0] = lows[cell];
            for (uint32_t s = 1; s < 8; ++s)
                c[s] = unzigzag(readBits(bits, 7 * uint64_t(w2) + (uint64_t(cell) * 7 + s - 1) * w1, w1));
            inverse8(c, out);
            return uint32_t(out[d]);
        }
    }
    return 0;
}


Layout layoutFor(const BrickDims& dims, uint64_t dataSize) {
    Layout l;
    l.blocks = dims.blocks();
    l.groups = (l.blocks + kGroupBlocks - 1) / kGroupBlocks;
    l.offsetBytes = dataSize <= UINT32_MAX ? 4 : 8;
    l.groupOffsets = align8(l.headers + l.blocks);
    l.data = align8(l.groupOffsets + (l.groups + 1) * l.offsetBytes);
    l.dataSize = dataSize;
    l.total = align8(l.data + dataSize + kPadBytes);
    return l;
}

Status encodeBrick(const BrickDims& dims, AttrType type, const BlockGather& gather, unsigned threads,
                   std::vector<uint8_t>& payload) {
    const uint64_t blocks = dims.blocks();
    const uint32_t nbx = dims.nbx(), nby = dims.nby();
    // Chunks of whole groups, encoded in parallel, then concatenated in block order.
    constexpr uint64_t kChunkBlocks = 256 * kGroupBlocks;
    const uint64_t chunks = (blocks + kChunkBlocks - 1) / kChunkBlocks;
    std::vector<std::vector<uint8_t>> data;
    std::vector<uint8_t> headers;
    try {
        data.resize(size_t(chunks));
        headers.assign(size_t(blocks), 0);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "cannot allocate the headers of a brick of " + std::to_string(blocks) + " blocks"};
    }
    std::atomic<bool> oom{false};
    parallelFor(chunks, threads, [&](uint64_t c) {
        uint32_t vals[kBlockVoxels];
        try {
            for (uint64_t b = c * kChunkBlocks; b < std::min(blocks, (c + 1) * kChunkBlocks); ++b) {
                gather(uint32_t(b % nbx), uint32_t((b / nbx) % nby), uint32_t(b / (uint64_t(nbx) * nby)), vals);
                headers[b] = encodeBlock(vals, type, data[c]);
            }
        } catch (const std::bad_alloc&) {
            oom = true;
        }
    });
    if (oom) return {ErrorCode::kOutOfMemory, "cannot allocate the block data of a brick"};
    uint64_t dataSize = 0;
    for (const auto& c : data) dataSize += c.size();
    const Layout l = layoutFor(dims, dataSize);
    try {
        payload.assign(size_t(l.total), 0);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(l.total) + " bytes for a brick"};
    }
    uint8_t* p = payload.data();
    std::memcpy(p, &blocks, 8);
    p[8] = uint8_t(l.offsetBytes);
    std::memcpy(p + l.headers, headers.data(), headers.size());
    uint64_t pos = 0;
    for (const auto& c : data) {
        if (!c.empty()) std::memcpy(p + l.data + pos, c.data(), c.size());
        pos += c.size();
    }
    const SizeTable& sizes = sizeTable(type);
    pos = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
        if (b % kGroupBlocks == 0) storeOffset(p + l.groupOffsets + (b / kGroupBlocks) * l.offsetBytes, pos, l.offsetBytes);
        pos += sizes.size[headers[b]];
    }
    storeOffset(p + l.groupOffsets + l.groups * l.offsetBytes, pos, l.offsetBytes);
    return Status::ok();
}

Status checkBrick(std::span<const uint8_t> payload, const BrickDims& dims, AttrType type, const std::string& what) {
    auto at = [&](uint64_t offset) { return what + ", offset " + std::to_string(offset) + ": "; };
    auto bad = [&](uint64_t offset, const std::string& m) { return Status(ErrorCode::kCorrupt, at(offset) + m); };
    if (payload.size() < kHeaderBytes)
        return {ErrorCode::kTruncated, at(0) + "a brick needs its 16-byte header, " + std::to_string(payload.size()) + " bytes"};
    // Every block has a header byte: a grid whose blocks outnumber the payload's bytes
    // (whose count may not even fit 64 bits) is truncated.
    const uint64_t blocksXY = uint64_t(dims.nbx()) * dims.nby();
    if (blocksXY == 0 || dims.nbz() == 0) return {ErrorCode::kCorrupt, at(0) + "a brick has no voxel"};
    if (blocksXY > payload.size() || dims.nbz() > payload.size() / blocksXY)
        return {ErrorCode::kTruncated, at(kHeaderBytes) + "a brick of " + std::to_string(dims.w) + "x" + std::to_string(dims.h) +
                                           "x" + std::to_string(dims.d) + " voxels needs more than its " +
                                           std::to_string(payload.size()) + " bytes"};
    const uint8_t* p = payload.data();
    const uint64_t blocks = loadLe<uint64_t>(p);
    const uint32_t offsetBytes = p[8];
    Layout l = layoutFor(dims, 0);
    if (blocks != l.blocks) return bad(0, "Num_Blocks " + std::to_string(blocks) + " is not " + std::to_string(l.blocks));
    if (offsetBytes != 4 && offsetBytes != 8) return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not 4 or 8");
    for (uint32_t i = 9; i < kHeaderBytes; ++i)
        if (p[i]) return bad(i, "Reserved byte is not zero");
    const uint64_t offsetsEnd = l.groupOffsets + (l.groups + 1) * offsetBytes;
    if (payload.size() < offsetsEnd)
        return {ErrorCode::kTruncated, at(l.headers) + "the headers and group offsets need " + std::to_string(offsetsEnd) +
                                           " bytes, the brick has " + std::to_string(payload.size())};
    for (uint64_t i = l.headers + l.blocks; i < l.groupOffsets; ++i)
        if (p[i]) return bad(i, "padding after Headers is not zero");
    const uint64_t dataSize = loadOffset(p + l.groupOffsets + offsetBytes * l.groups, offsetBytes);
    if (dataSize > payload.size())
        return {ErrorCode::kTruncated, at(l.groupOffsets + offsetBytes * l.groups) + "Block_Data_Size " +
                                           std::to_string(dataSize) + " exceeds the brick's " +
                                           std::to_string(payload.size()) + " bytes"};
    l = layoutFor(dims, dataSize);
    if (offsetBytes != l.offsetBytes)
        return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not the canonical " + std::to_string(l.offsetBytes));
    if (payload.size() < l.total)
        return {ErrorCode::kTruncated,
                at(l.data) + "the brick is " + std::to_string(payload.size()) + " bytes, its arrays need " + std::to_string(l.total)};
    if (payload.size() > l.total)
        return bad(l.total, "the brick is " + std::to_string(payload.size()) + " bytes, expected " + std::to_string(l.total));
    for (uint64_t i = offsetsEnd; i < l.data; ++i)
        if (p[i]) return bad(i, "padding after Group_Offsets is not zero");
    const SizeTable& sizes = sizeTable(type);
    uint64_t pos = 0;
    for (uint64_t g = 0; g < l.groups; ++g) {
        const uint64_t start = loadOffset(p + l.groupOffsets + offsetBytes * g, offsetBytes);
        if (start != pos)
            return bad(l.groupOffsets + offsetBytes * g, "Group_Offsets[" + std::to_string(g) + "] = " + std::to_string(start) +
                                                             ", the blocks before it end at " + std::to_string(pos));
        for (uint64_t b = g * kGroupBlocks; b < std::min(l.blocks, (g + 1) * kGroupBlocks); ++b) {
            const uint16_t s = sizes.size[p[l.headers + b]];
            if (s == kInvalidSize) return bad(l.headers + b, "block " + std::to_string(b) + " has invalid header " + hex(p[l.headers + b]));
            pos += s;
        }
    }
    if (pos != dataSize)
        return bad(l.groupOffsets + offsetBytes * l.groups,
                   "the blocks end at " + std::to_string(pos) + ", Block_Data_Size is " + std::to_string(dataSize));
    for (uint64_t i = l.data + dataSize; i < l.total; ++i)
        if (p[i]) return bad(i, "the padding after Block_Data is not zero");
    return Status::ok();
}

BrickView::BrickView(const uint8_t* payload, const BrickDims& dims, AttrType type)
    : mDims(dims), mType(type), mOffsetBytes(payload[8]), mSizes(&sizeTable(type)) {
    Layout l = layoutFor(dims, 0);
    l.groupOffsets = align8(l.headers + l.blocks);
    mHeaders = payload + l.headers;
    mGroupOffsets = payload + l.groupOffsets;
    mData = payload + align8(l.groupOffsets + (l.groups + 1) * mOffsetBytes);
}

const uint8_t* BrickView::blockData(uint64_t b) const {
    const uint64_t g = b / kGroupBlocks;
    uint64_t off = loadOffset(mGroupOffsets + mOffsetBytes * g, mOffsetBytes);
    for (uint64_t i = g * kGroupBlocks; i < b; ++i) off += mSizes->size[mHeaders[i]];
    return mData + off;
}

}  // namespace qs::detail::brick
