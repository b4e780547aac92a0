// QuadStack — the brick codec (qs/detail/brick_codec.h; normative description:
// format-spec/codec-brick.md): 4 × 4 × 4 blocks after Guthe & Goesele (VMV 2016), as the
// QuadStack paper §7.2 describes them.
#include "qs/detail/brick_codec.h"

#include <algorithm>
#include <array>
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

// LSB-first bit fields appended to a byte vector; flush() writes the last partial byte.
class BitWriter {
public:
    explicit BitWriter(std::vector<uint8_t>& out) : mOut(out) {}
    void put(uint64_t v, uint32_t k) {  // k <= 56
        if (!k) return;
        mAcc |= (v & (~uint64_t(0) >> (64 - k))) << mFill;
        mFill += k;
        for (; mFill >= 8; mFill -= 8, mAcc >>= 8) mOut.push_back(uint8_t(mAcc));
    }
    void flush() {
        if (mFill) mOut.push_back(uint8_t(mAcc));
        mAcc = 0;
        mFill = 0;
    }

private:
    std::vector<uint8_t>& mOut;
    uint64_t mAcc = 0;
    uint32_t mFill = 0;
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

// One lifting pass per axis over a 2×2×2 cell (index z*4 + y*2 + x), in the order of the
// strides; step(low, high) transforms one pair in place.
template <int Stride, typename Step>
inline void liftPass(int64_t (&v)[8], Step step) {
    for (int i = 0; i < 8; ++i)
        if (!(i & Stride)) step(v[i], v[i + Stride]);
}
template <int S0, int S1, int S2, typename Step>
inline void lift8(const int64_t (&in)[8], int64_t (&out)[8], Step step) {
    for (int i = 0; i < 8; ++i) out[i] = in[i];
    liftPass<S0>(out, step);
    liftPass<S1>(out, step);
    liftPass<S2>(out, step);
}
// S-transform of a cell: in[z*4 + y*2 + x] -> out[hz*4 + hy*2 + hx] (out[0] the low).
void forward8(const int64_t (&in)[8], int64_t (&out)[8]) {
    lift8<1, 2, 4>(in, out, [](int64_t& a, int64_t& b) {
        const int64_t h = a - b;
        a = b + (h >> 1);
        b = h;
    });
}
void inverse8(const int64_t (&in)[8], int64_t (&out)[8]) {
    lift8<4, 2, 1>(in, out, [](int64_t& l, int64_t& h) {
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
            bits.flush();
            return makeHeader(mode, kMin);
        case Mode::kGradient:
            putValue(out, uint64_t(plane.base), 2 * a);
            for (int64_t g : {plane.gx, plane.gy, plane.gz}) putValue(out, uint64_t(g), a);
            for (uint32_t i = 0; i < kBlockVoxels; ++i) {
                const int64_t pred = plane.base + plane.gx * int64_t(i & 3) + plane.gy * int64_t((i >> 2) & 3) +
                                     plane.gz * int64_t(i >> 4);
                bits.put(uint64_t(int64_t(v[i]) - pred), plane.k);
            }
            bits.flush();
            return makeHeader(mode, plane.k);
        default:
            putValue(out, uint64_t(haar.dc), a);
            for (int64_t d : haar.level2) bits.put(zigzag(d), w2);
            for (const auto& cell : haar.level1)
                for (int64_t d : cell) bits.put(zigzag(d), w1);
            bits.flush();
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

namespace {

// Bytes of n bit fields of k bits; UINT64_MAX where n·k does not fit 64 bits.
uint64_t fieldBytes(uint64_t n, uint32_t k) {
    uint64_t bits = 0;
    if (__builtin_mul_overflow(n, uint64_t(k), &bits)) return UINT64_MAX;
    return bits / 8 + (bits % 8 != 0);
}

uint64_t voxelCount(const BrickDims& d) {
    uint64_t n = 0;
    if (__builtin_mul_overflow(uint64_t(d.w) * d.h, uint64_t(d.d), &n)) return UINT64_MAX;
    return n;
}

// ORs a field of k <= 57 bits into a zeroed bit array (8 writable bytes after its byte).
inline void orBits(uint8_t* p, uint64_t pos, uint64_t v) {
    uint64_t word = loadLe<uint64_t>(p + (pos >> 3));
    word |= v << (pos & 7);
    std::memcpy(p + (pos >> 3), &word, 8);
}

// A block's code (header byte, payload) as the dictionary compares them.
struct BlockCode {
    uint8_t header;
    const uint8_t* payload;
    uint32_t size;
    bool operator==(const BlockCode& o) const {
        return header == o.header && size == o.size && std::memcmp(payload, o.payload, size) == 0;
    }
};
// A block code's hash: 8 bytes at a time, multiplied and folded.
uint64_t hashCode(const BlockCode& c) {
    constexpr uint64_t kMul = 0x9E3779B97F4A7C15ull;
    uint64_t h = (uint64_t(c.header) << 32 | c.size) * kMul;
    uint32_t i = 0;
    for (; i + 8 <= c.size; i += 8) h = (h ^ loadLe<uint64_t>(c.payload + i)) * kMul, h ^= h >> 29;
    if (i < c.size) {
        uint64_t tail = 0;
        std::memcpy(&tail, c.payload + i, c.size - i);
        h = (h ^ tail) * kMul, h ^= h >> 29;
    }
    return h ^ (h >> 32);
}

// The distinct codes of a sequence, numbered in first-seen order (open addressing, at
// most half full).
class CodeIndex {
public:
    // The number of code among entries, appending it when new.
    uint32_t find(const BlockCode& code, std::vector<BlockCode>& entries) {
        if (2 * (entries.size() + 1) > mSlots.size()) grow(entries.size());
        const uint64_t h = hashCode(code);
        const uint64_t mask = mSlots.size() - 1;
        for (uint64_t i = h & mask;; i = (i + 1) & mask) {
            uint32_t& slot = mSlots[size_t(i)];
            if (slot == UINT32_MAX) {
                slot = uint32_t(entries.size());
                entries.push_back(code);
                mHashes.push_back(h);
                return slot;
            }
            if (mHashes[slot] == h && entries[slot] == code) return slot;
        }
    }

private:
    void grow(size_t entries) {
        std::vector<uint32_t> slots(std::max<size_t>(1024, 2 * mSlots.size()), UINT32_MAX);
        const uint64_t mask = slots.size() - 1;
        for (size_t e = 0; e < entries; ++e) {
            uint64_t i = mHashes[e] & mask;
            while (slots[size_t(i)] != UINT32_MAX) i = (i + 1) & mask;
            slots[size_t(i)] = uint32_t(e);
        }
        mSlots.swap(slots);
    }
    std::vector<uint32_t> mSlots;
    std::vector<uint64_t> mHashes;
};

}  // namespace

uint64_t packedSize(const BrickDims& dims, uint32_t bits) {
    const uint64_t bytes = fieldBytes(voxelCount(dims), bits);
    return bytes > UINT64_MAX / 2 ? UINT64_MAX : align8(kHeaderBytes + bytes + kPadBytes);
}

DictionaryLayout dictionaryLayoutFor(const BrickDims& dims, uint64_t entries, uint64_t entryDataSize) {
    DictionaryLayout l;
    l.blocks = dims.blocks();
    l.entries = entries;
    l.indexBits = bitWidth(entries - 1);
    l.offsetBytes = entryDataSize <= UINT32_MAX ? 4 : 8;
    l.entryOffsets = align8(l.indices + fieldBytes(l.blocks, l.indexBits));
    l.data = align8(l.entryOffsets + (entries + 1) * l.offsetBytes);
    l.dataSize = entryDataSize;
    l.total = align8(l.data + entryDataSize + kPadBytes);
    return l;
}

RunsLayout runsLayoutFor(const BrickDims& dims, uint32_t valueBits, uint32_t countBits, uint64_t runs) {
    RunsLayout l;
    l.columns = uint64_t(dims.w) * dims.h;
    l.groups = (l.columns + kGroupBlocks - 1) / kGroupBlocks;
    l.runs = runs;
    l.valueBits = valueBits;
    l.topBits = bitWidth(dims.d - 1);
    l.countBits = countBits;
    l.offsetBytes = runs <= UINT32_MAX ? 4 : 8;
    const uint64_t countBytes = fieldBytes(l.columns, countBits), runBytes = fieldBytes(runs, l.runBits());
    if (countBytes > UINT64_MAX / 4 || runBytes > UINT64_MAX / 4) {
        l.groupOffsets = l.data = l.total = UINT64_MAX;
        return l;
    }
    l.groupOffsets = align8(l.counts + countBytes);
    l.data = align8(l.groupOffsets + (l.groups + 1) * l.offsetBytes);
    l.total = align8(l.data + runBytes + kPadBytes);
    return l;
}

Status encodeBrick(const BrickDims& dims, AttrType type, const BlockGather& gather, unsigned threads,
                   std::vector<uint8_t>& payload, uint32_t layouts, const ColumnGather* columns,
                   std::array<uint64_t, kLayoutCount>* layoutSizes) {
    const uint64_t blocks = dims.blocks();
    const uint32_t nbx = dims.nbx(), nby = dims.nby();
    auto blockAt = [&](uint64_t b, uint32_t (&vals)[kBlockVoxels]) {
        gather(uint32_t(b % nbx), uint32_t((b / nbx) % nby), uint32_t(b / (uint64_t(nbx) * nby)), vals);
    };
    // Chunks of whole groups, encoded in parallel, then concatenated in block order. The
    // block codes only where a layout that holds them (0, 2) is allowed; the others need the
    // largest value alone.
    const bool codes = (layouts & (kBlocksOnly | 1u << uint32_t(PayloadLayout::kDictionary))) != 0;
    // Column runs alone (read from `columns`) need no pass over the blocks.
    const bool blockPass = codes || (layouts & (1u << uint32_t(PayloadLayout::kPacked))) || !columns;
    constexpr uint64_t kChunkBlocks = 256 * kGroupBlocks;
    const uint64_t chunks = blockPass ? (blocks + kChunkBlocks - 1) / kChunkBlocks : 0;
    std::vector<std::vector<uint8_t>> data;
    std::vector<uint32_t> chunkMax;
    std::vector<uint8_t> headers;
    try {
        data.resize(size_t(chunks));
        chunkMax.assign(size_t(chunks), 0);
        if (codes) headers.assign(size_t(blocks), 0);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "cannot allocate the headers of a brick of " + std::to_string(blocks) + " blocks"};
    }
    std::atomic<bool> oom{false};
    parallelFor(chunks, threads, [&](uint64_t c) {
        uint32_t vals[kBlockVoxels];
        try {
            for (uint64_t b = c * kChunkBlocks; b < std::min(blocks, (c + 1) * kChunkBlocks); ++b) {
                blockAt(b, vals);
                chunkMax[c] = std::max(chunkMax[c], *std::max_element(vals, vals + kBlockVoxels));
                if (codes) headers[b] = encodeBlock(vals, type, data[c]);
            }
        } catch (const std::bad_alloc&) {
            oom = true;
        }
    });
    if (oom) return {ErrorCode::kOutOfMemory, "cannot allocate the block data of a brick"};
    uint64_t dataSize = 0;
    uint32_t maxValue = 0;
    for (uint64_t c = 0; c < chunks; ++c) dataSize += data[c].size(), maxValue = std::max(maxValue, chunkMax[c]);
    const SizeTable& sizes = sizeTable(type);

    // The exact size of every allowed layout; the smallest wins, ties to the lower one.
    uint64_t size[kLayoutCount];
    std::fill(std::begin(size), std::end(size), UINT64_MAX);
    const Layout l = layoutFor(dims, dataSize);
    if (layouts & kBlocksOnly) size[0] = l.total;
    const uint32_t bits = bitWidth(maxValue);
    if (layouts & (1u << uint32_t(PayloadLayout::kPacked))) size[1] = packedSize(dims, bits);
    std::vector<uint32_t> entryOf;
    std::vector<BlockCode> entries;
    uint64_t entryDataSize = 0;
    if (layouts & (1u << uint32_t(PayloadLayout::kDictionary))) {
        try {
            entryOf.resize(size_t(blocks));
            // Num_Entries is a u32: with more distinct blocks the layout is not a candidate.
            if (blocks < UINT32_MAX) {
                CodeIndex index;
                uint64_t b = 0;
                for (uint64_t c = 0; c < chunks; ++c) {
                    const uint8_t* p = data[c].data();
                    for (; b < std::min(blocks, (c + 1) * kChunkBlocks); ++b) {
                        const BlockCode code{headers[b], p, sizes.size[headers[b]]};
                        p += code.size;
                        const size_t before = entries.size();
                        entryOf[b] = index.find(code, entries);
                        if (entries.size() > before) entryDataSize += 1 + code.size;
                    }
                }
            }
            if (blocks < UINT32_MAX) size[2] = dictionaryLayoutFor(dims, entries.size(), entryDataSize).total;
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate the block dictionary of a brick"};
        }
    }
    // Layout 3: the runs of every column, from `columns` or read off the blocks.
    ColumnGather fromBlocks = [&](uint32_t x, uint32_t y, std::vector<Run>& runs) {
        runs.clear();
        uint32_t v[kBlockVoxels];
        for (uint32_t bz = 0; bz < dims.nbz(); ++bz) {
            gather(x >> 2, y >> 2, bz, v);
            for (uint32_t lz = 0; lz < 4 && 4 * bz + lz < dims.d; ++lz) {
                const uint32_t value = v[(x & 3) + 4 * (y & 3) + 16 * lz];
                if (!runs.empty() && runs.back().value == value) runs.back().lastZ = 4 * bz + lz;
                else runs.push_back({value, 4 * bz + lz});
            }
        }
    };
    const ColumnGather& columnRuns = columns ? *columns : fromBlocks;
    std::vector<uint32_t> runCount;
    RunsLayout rl;
    if (layouts & (1u << uint32_t(PayloadLayout::kColumnRuns))) {
        try {
            runCount.resize(size_t(uint64_t(dims.w) * dims.h));
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate the run counts of a brick"};
        }
        std::vector<uint64_t> rowRuns(dims.h, 0);
        std::vector<uint32_t> rowMax(dims.h, 0), rowMaxCount(dims.h, 0);
        parallelFor(dims.h, threads, [&](uint64_t y) {
            std::vector<Run> runs;
            for (uint32_t x = 0; x < dims.w; ++x) {
                columnRuns(x, uint32_t(y), runs);
                runCount[size_t(y * dims.w + x)] = uint32_t(runs.size());
                rowRuns[y] += runs.size();
                rowMaxCount[y] = std::max(rowMaxCount[y], uint32_t(runs.size()));
                for (const Run& r : runs) rowMax[y] = std::max(rowMax[y], r.value);
            }
        });
        uint64_t total = 0;
        uint32_t maxRunValue = 0, maxCount = 0;
        for (uint32_t y = 0; y < dims.h; ++y)
            total += rowRuns[y], maxRunValue = std::max(maxRunValue, rowMax[y]), maxCount = std::max(maxCount, rowMaxCount[y]);
        rl = runsLayoutFor(dims, bitWidth(maxRunValue), bitWidth(maxCount), total);
        if (rl.runBits() <= kMaxRunBits) size[3] = rl.total;
    }
    if (layoutSizes && layouts == kAllLayouts)  // each layout alone; the blocks where it cannot hold the brick
        for (uint32_t k = 0; k < kLayoutCount; ++k) (*layoutSizes)[k] = size[k] != UINT64_MAX ? size[k] : size[0];
    uint32_t chosen = kLayoutCount;
    for (uint32_t k = 0; k < kLayoutCount; ++k)
        if (size[k] != UINT64_MAX && (chosen == kLayoutCount || size[k] < size[chosen])) chosen = k;
    if (chosen == kLayoutCount) {  // no allowed layout applies: the blocks
        if (!codes) return encodeBrick(dims, type, gather, threads, payload, kBlocksOnly, columns);
        chosen = 0, size[0] = l.total;
    }
    try {
        payload.assign(size_t(size[chosen]), 0);
    } catch (const std::bad_alloc&) {
        return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(size[chosen]) + " bytes for a brick"};
    }
    uint8_t* p = payload.data();
    std::memcpy(p, &blocks, 8);
    p[9] = uint8_t(chosen);
    switch (PayloadLayout(chosen)) {
        case PayloadLayout::kBlocks: {
            p[8] = uint8_t(l.offsetBytes);
            std::memcpy(p + l.headers, headers.data(), headers.size());
            uint64_t pos = 0;
            for (const auto& c : data) {
                if (!c.empty()) std::memcpy(p + l.data + pos, c.data(), c.size());
                pos += c.size();
            }
            pos = 0;
            for (uint64_t b = 0; b < blocks; ++b) {
                if (b % kGroupBlocks == 0) storeOffset(p + l.groupOffsets + (b / kGroupBlocks) * l.offsetBytes, pos, l.offsetBytes);
                pos += sizes.size[headers[b]];
            }
            storeOffset(p + l.groupOffsets + l.groups * l.offsetBytes, pos, l.offsetBytes);
            break;
        }
        case PayloadLayout::kPacked: {
            // The voxels once more, in grid order (the bit fields share bytes: one writer).
            p[10] = uint8_t(bits);
            uint8_t* values = p + kHeaderBytes;
            uint32_t vals[kBlockVoxels];
            for (uint64_t b = 0; b < blocks && bits; ++b) {
                blockAt(b, vals);
                const uint32_t bx = uint32_t(b % nbx), by = uint32_t((b / nbx) % nby), bz = uint32_t(b / (uint64_t(nbx) * nby));
                for (uint32_t i = 0; i < kBlockVoxels; ++i) {
                    const uint32_t x = 4 * bx + (i & 3), y = 4 * by + ((i >> 2) & 3), z = 4 * bz + (i >> 4);
                    if (x >= dims.w || y >= dims.h || z >= dims.d) continue;
                    orBits(values, ((uint64_t(z) * dims.h + y) * dims.w + x) * bits, vals[i]);
                }
            }
            break;
        }
        case PayloadLayout::kDictionary: {
            const DictionaryLayout dl = dictionaryLayoutFor(dims, entries.size(), entryDataSize);
            p[8] = uint8_t(dl.offsetBytes);
            p[10] = uint8_t(dl.indexBits);
            const uint32_t count = uint32_t(entries.size());
            std::memcpy(p + 12, &count, 4);
            if (dl.indexBits)
                for (uint64_t b = 0; b < blocks; ++b) orBits(p + dl.indices, b * dl.indexBits, entryOf[b]);
            uint64_t pos = 0;
            for (uint64_t e = 0; e < entries.size(); ++e) {
                storeOffset(p + dl.entryOffsets + e * dl.offsetBytes, pos, dl.offsetBytes);
                p[dl.data + pos] = entries[e].header;
                if (entries[e].size) std::memcpy(p + dl.data + pos + 1, entries[e].payload, entries[e].size);
                pos += 1 + entries[e].size;
            }
            storeOffset(p + dl.entryOffsets + entries.size() * dl.offsetBytes, pos, dl.offsetBytes);
            break;
        }
        case PayloadLayout::kColumnRuns: {
            p[8] = uint8_t(rl.offsetBytes);
            p[10] = uint8_t(rl.valueBits);
            p[11] = uint8_t(rl.topBits);
            p[12] = uint8_t(rl.countBits);
            uint64_t pos = 0;
            for (uint64_t c = 0; c < rl.columns; ++c) {
                if (c % kGroupBlocks == 0) storeOffset(p + rl.groupOffsets + (c / kGroupBlocks) * rl.offsetBytes, pos, rl.offsetBytes);
                orBits(p + rl.counts, c * rl.countBits, runCount[size_t(c)]);
                pos += runCount[size_t(c)];
            }
            storeOffset(p + rl.groupOffsets + rl.groups * rl.offsetBytes, pos, rl.offsetBytes);
            // The runs, rows in `parts` chunks: each chunk into its own buffer from the bit at
            // which its first run starts, then ORed into place (the same bits either way).
            const uint32_t parts = uint32_t(std::min<uint64_t>(resolveThreads(threads), dims.h));
            std::vector<uint64_t> rowStart(size_t(dims.h) + 1, 0);
            for (uint32_t y = 0; y < dims.h; ++y) {
                uint64_t n = 0;
                for (uint32_t x = 0; x < dims.w; ++x) n += runCount[size_t(uint64_t(y) * dims.w + x)];
                rowStart[y + 1] = rowStart[y] + n;
            }
            auto writeRows = [&](uint32_t y0, uint32_t y1, uint8_t* out, uint64_t bit) {
                std::vector<Run> runs;
                for (uint32_t y = y0; y < y1; ++y)
                    for (uint32_t x = 0; x < dims.w; ++x) {
                        columnRuns(x, y, runs);
                        for (const Run& r : runs) {
                            orBits(out, bit, r.value | uint64_t(r.lastZ) << rl.valueBits);
                            bit += rl.runBits();
                        }
                    }
            };
            if (parts <= 1) {
                writeRows(0, dims.h, p + rl.data, 0);
                break;
            }
            std::vector<std::vector<uint8_t>> part(parts);
            std::atomic<bool> partOom{false};
            parallelFor(parts, parts, [&](uint64_t t) {
                const uint32_t y0 = uint32_t(uint64_t(dims.h) * t / parts), y1 = uint32_t(uint64_t(dims.h) * (t + 1) / parts);
                const uint64_t bit0 = rowStart[y0] * rl.runBits(), bit1 = rowStart[y1] * rl.runBits();
                try {
                    part[t].assign(size_t((bit1 - bit0 + (bit0 & 7) + 7) / 8 + 8), 0);  // + 8: orBits' word
                } catch (const std::bad_alloc&) {
                    partOom = true;
                    return;
                }
                writeRows(y0, y1, part[t].data(), bit0 & 7);
            });
            if (partOom) return {ErrorCode::kOutOfMemory, "cannot allocate the runs of a brick"};
            for (uint32_t t = 0; t < parts; ++t) {
                const uint32_t y0 = uint32_t(uint64_t(dims.h) * t / parts), y1 = uint32_t(uint64_t(dims.h) * (t + 1) / parts);
                const uint64_t bit0 = rowStart[y0] * rl.runBits(), bit1 = rowStart[y1] * rl.runBits();
                uint8_t* dst = p + rl.data + bit0 / 8;
                const size_t bytes = size_t((bit1 - bit0 + (bit0 & 7) + 7) / 8);
                for (size_t i = 0; i < bytes; ++i) dst[i] |= part[t][i];
            }
            break;
        }
    }
    return Status::ok();
}

namespace {

// The checks of one layout (codec-brick.md "Checks", step 3 on), after the common header.
class BrickChecker {
public:
    BrickChecker(std::span<const uint8_t> payload, const BrickDims& dims, AttrType type, const std::string& what)
        : mPayload(payload), mP(payload.data()), mDims(dims), mType(type), mWhat(what) {}

    Status blocks(uint64_t blocks) const;
    Status packed() const;
    Status dictionary(uint64_t blocks) const;
    Status columnRuns() const;

    std::string at(uint64_t offset) const { return mWhat + ", offset " + std::to_string(offset) + ": "; }
    Status bad(uint64_t offset, const std::string& m) const { return {ErrorCode::kCorrupt, at(offset) + m}; }
    Status truncated(uint64_t offset, const std::string& m) const { return {ErrorCode::kTruncated, at(offset) + m}; }
    uint64_t size() const { return mPayload.size(); }
    // The first non-zero byte of [from, to), or `to`.
    uint64_t nonZero(uint64_t from, uint64_t to) const {
        for (uint64_t i = from; i < to; ++i)
            if (mP[i]) return i;
        return to;
    }
    Status zeros(uint64_t from, uint64_t to, const char* what) const {
        const uint64_t i = nonZero(from, to);
        return i == to ? Status::ok() : bad(i, std::string(what) + " is not zero");
    }
    // The bits of byte (bits / 8) at and above bit (bits % 8) are zero.
    Status zeroTail(uint64_t start, uint64_t bits, const char* what) const {
        if (bits % 8 && mP[start + bits / 8] >> (bits % 8)) return bad(start + bits / 8, std::string(what) + " is not zero");
        return Status::ok();
    }
    // Layouts 0 and 2 after their offsets: the data size (the last offset, at `at`), then
    // from the arrays it gives (`arraysFor`) the canonical Offset_Bytes, the payload's size
    // and the zero bytes between the offsets and the data.
    struct Arrays {
        uint32_t offsetBytes;
        uint64_t data, total;
    };
    template <typename ArraysFor>
    Status dataArrays(uint64_t at, const char* name, uint32_t offsetBytes, uint64_t offsetsEnd, const char* padding,
                      ArraysFor arraysFor, uint64_t& dataSize) const {
        dataSize = loadOffset(mP + at, offsetBytes);
        if (dataSize > size())
            return truncated(at, std::string(name) + " " + std::to_string(dataSize) + " exceeds the brick's " +
                                     std::to_string(size()) + " bytes");
        const Arrays a = arraysFor(dataSize);
        if (offsetBytes != a.offsetBytes)
            return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not the canonical " + std::to_string(a.offsetBytes));
        QS_RETURN_IF_ERROR(totalSize(a.total, a.data));
        return zeros(offsetsEnd, a.data, padding);
    }
    Status totalSize(uint64_t total, uint64_t dataStart) const {
        if (size() < total)
            return truncated(dataStart, "the brick is " + std::to_string(size()) + " bytes, its arrays need " + std::to_string(total));
        if (size() > total) return bad(total, "the brick is " + std::to_string(size()) + " bytes, expected " + std::to_string(total));
        return Status::ok();
    }

private:
    std::span<const uint8_t> mPayload;
    const uint8_t* mP;
    BrickDims mDims;
    AttrType mType;
    const std::string& mWhat;
};

Status BrickChecker::blocks(uint64_t blocks) const {
    // Every block has a header byte: more blocks than bytes is a truncated payload.
    if (blocks > size())
        return truncated(kHeaderBytes, "a brick of " + std::to_string(blocks) + " blocks needs more than its " +
                                           std::to_string(size()) + " bytes");
    const uint32_t offsetBytes = mP[8];
    Layout l = layoutFor(mDims, 0);
    if (offsetBytes != 4 && offsetBytes != 8) return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not 4 or 8");
    QS_RETURN_IF_ERROR(zeros(10, kHeaderBytes, "Reserved byte"));
    const uint64_t offsetsEnd = l.groupOffsets + (l.groups + 1) * offsetBytes;
    if (size() < offsetsEnd)
        return truncated(l.headers, "the headers and group offsets need " + std::to_string(offsetsEnd) + " bytes, the brick has " +
                                        std::to_string(size()));
    QS_RETURN_IF_ERROR(zeros(l.headers + l.blocks, l.groupOffsets, "padding after Headers"));
    uint64_t dataSize = 0;
    auto arrays = [&](uint64_t bytes) {
        l = layoutFor(mDims, bytes);
        return Arrays{l.offsetBytes, l.data, l.total};
    };
    QS_RETURN_IF_ERROR(dataArrays(l.groupOffsets + offsetBytes * l.groups, "Block_Data_Size", offsetBytes, offsetsEnd,
                                  "padding after Group_Offsets", arrays, dataSize));
    const SizeTable& sizes = sizeTable(mType);
    uint64_t pos = 0;
    for (uint64_t g = 0; g < l.groups; ++g) {
        const uint64_t start = loadOffset(mP + l.groupOffsets + offsetBytes * g, offsetBytes);
        if (start != pos)
            return bad(l.groupOffsets + offsetBytes * g, "Group_Offsets[" + std::to_string(g) + "] = " + std::to_string(start) +
                                                             ", the blocks before it end at " + std::to_string(pos));
        for (uint64_t b = g * kGroupBlocks; b < std::min(l.blocks, (g + 1) * kGroupBlocks); ++b) {
            const uint16_t s = sizes.size[mP[l.headers + b]];
            if (s == kInvalidSize)
                return bad(l.headers + b, "block " + std::to_string(b) + " has invalid header " + hex(mP[l.headers + b]));
            pos += s;
        }
    }
    if (pos != dataSize)
        return bad(l.groupOffsets + offsetBytes * l.groups,
                   "the blocks end at " + std::to_string(pos) + ", Block_Data_Size is " + std::to_string(dataSize));
    return zeros(l.data + dataSize, l.total, "the padding after Block_Data");
}

Status BrickChecker::packed() const {
    if (mP[8]) return bad(8, "Offset_Bytes " + std::to_string(mP[8]) + " is not 0 in a packed brick");
    const uint32_t bits = mP[10];
    if (bits > 8 * attrBytes(mType))
        return bad(10, "Bits " + std::to_string(bits) + " exceeds the " + std::to_string(8 * attrBytes(mType)) + " bits of the values");
    QS_RETURN_IF_ERROR(zeros(11, kHeaderBytes, "Reserved byte"));
    const uint64_t total = packedSize(mDims, bits);
    if (total > size())
        return truncated(kHeaderBytes, "the values of " + std::to_string(mDims.w) + "x" + std::to_string(mDims.h) + "x" +
                                           std::to_string(mDims.d) + " voxels at " + std::to_string(bits) +
                                           " bits need more than the brick's " + std::to_string(size()) + " bytes");
    QS_RETURN_IF_ERROR(totalSize(total, kHeaderBytes));
    const uint64_t valueBits = voxelCount(mDims) * bits;
    QS_RETURN_IF_ERROR(zeroTail(kHeaderBytes, valueBits, "the padding after the last value"));
    return zeros(kHeaderBytes + (valueBits + 7) / 8, total, "the padding after Values");
}

Status BrickChecker::dictionary(uint64_t blocks) const {
    const uint32_t offsetBytes = mP[8];
    if (offsetBytes != 4 && offsetBytes != 8) return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not 4 or 8");
    if (mP[11]) return bad(11, "Reserved byte is not zero");
    const uint64_t entries = loadLe<uint32_t>(mP + 12);
    if (entries == 0 || entries > blocks)
        return bad(12, "Num_Entries " + std::to_string(entries) + " is not in [1, " + std::to_string(blocks) + "]");
    DictionaryLayout l = dictionaryLayoutFor(mDims, entries, 0);
    if (mP[10] != l.indexBits)
        return bad(10, "Index_Bits " + std::to_string(mP[10]) + " is not " + std::to_string(l.indexBits) + " for " +
                           std::to_string(entries) + " entries");
    const uint64_t offsetsEnd = l.entryOffsets + (entries + 1) * offsetBytes;
    if (fieldBytes(blocks, l.indexBits) > size() || size() < offsetsEnd)
        return truncated(l.indices, "the indices and entry offsets need " + std::to_string(offsetsEnd) + " bytes, the brick has " +
                                        std::to_string(size()));
    const uint64_t indexBits = blocks * l.indexBits;
    QS_RETURN_IF_ERROR(zeroTail(l.indices, indexBits, "the padding after the last index"));
    QS_RETURN_IF_ERROR(zeros(l.indices + (indexBits + 7) / 8, l.entryOffsets, "padding after Indices"));
    uint64_t dataSize = 0;
    auto arrays = [&](uint64_t bytes) {
        l = dictionaryLayoutFor(mDims, entries, bytes);
        return Arrays{l.offsetBytes, l.data, l.total};
    };
    QS_RETURN_IF_ERROR(dataArrays(l.entryOffsets + offsetBytes * entries, "Entry_Data_Size", offsetBytes, offsetsEnd,
                                  "padding after Entry_Offsets", arrays, dataSize));
    const SizeTable& sizes = sizeTable(mType);
    uint64_t pos = 0;
    for (uint64_t e = 0; e < entries; ++e) {
        const uint64_t at = l.entryOffsets + offsetBytes * e;
        const uint64_t start = loadOffset(mP + at, offsetBytes);
        if (start != pos)
            return bad(at, "Entry_Offsets[" + std::to_string(e) + "] = " + std::to_string(start) + ", the entries before it end at " +
                               std::to_string(pos));
        if (pos >= dataSize)
            return bad(at, "entry " + std::to_string(e) + " starts at " + std::to_string(pos) + ", Entry_Data_Size is " +
                               std::to_string(dataSize));
        const uint8_t h = mP[l.data + pos];
        if (sizes.size[h] == kInvalidSize) return bad(l.data + pos, "entry " + std::to_string(e) + " has invalid header " + hex(h));
        pos += 1 + sizes.size[h];
    }
    if (pos != dataSize)
        return bad(l.entryOffsets + offsetBytes * entries,
                   "the entries end at " + std::to_string(pos) + ", Entry_Data_Size is " + std::to_string(dataSize));
    // Entries in order of first use, every one used.
    uint64_t next = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
        const uint64_t e = readBits(mP + l.indices, b * l.indexBits, l.indexBits);
        if (e > next)
            return bad(l.indices + b * l.indexBits / 8, "block " + std::to_string(b) + " names entry " + std::to_string(e) +
                                                           ", the next unused entry is " + std::to_string(next));
        if (e == next) ++next;
    }
    if (next != entries)
        return bad(12, "Num_Entries is " + std::to_string(entries) + ", the blocks use " + std::to_string(next));
    return zeros(l.data + dataSize, l.total, "the padding after Entry_Data");
}

Status BrickChecker::columnRuns() const {
    const uint32_t offsetBytes = mP[8], valueBits = mP[10], topBits = mP[11], countBits = mP[12];
    if (offsetBytes != 4 && offsetBytes != 8) return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not 4 or 8");
    if (valueBits > 8 * attrBytes(mType))
        return bad(10, "Value_Bits " + std::to_string(valueBits) + " exceeds the " + std::to_string(8 * attrBytes(mType)) +
                           " bits of the values");
    if (topBits != bitWidth(mDims.d - 1))
        return bad(11, "Top_Bits " + std::to_string(topBits) + " is not " + std::to_string(bitWidth(mDims.d - 1)) +
                           ", the bit width of the depth " + std::to_string(mDims.d) + " minus 1");
    if (countBits == 0 || countBits > bitWidth(mDims.d))
        return bad(12, "Count_Bits " + std::to_string(countBits) + " is not in [1, " + std::to_string(bitWidth(mDims.d)) + "]");
    if (valueBits + topBits > kMaxRunBits)
        return bad(10, "Value_Bits + Top_Bits = " + std::to_string(valueBits + topBits) + " exceeds " + std::to_string(kMaxRunBits));
    QS_RETURN_IF_ERROR(zeros(13, kHeaderBytes, "Reserved byte"));
    RunsLayout l = runsLayoutFor(mDims, valueBits, countBits, 0);
    const uint64_t offsetsEnd = l.groupOffsets == UINT64_MAX ? UINT64_MAX : l.groupOffsets + (l.groups + 1) * offsetBytes;
    if (size() < offsetsEnd)
        return truncated(l.counts, "the run counts and group offsets need " + std::to_string(offsetsEnd) + " bytes, the brick has " +
                                       std::to_string(size()));
    const uint64_t countFieldBits = l.columns * countBits;
    QS_RETURN_IF_ERROR(zeroTail(l.counts, countFieldBits, "the padding after the last run count"));
    QS_RETURN_IF_ERROR(zeros(l.counts + (countFieldBits + 7) / 8, l.groupOffsets, "padding after Counts"));
    const uint64_t lastAt = l.groupOffsets + offsetBytes * l.groups;
    const uint64_t runs = loadOffset(mP + lastAt, offsetBytes);
    if (runs > voxelCount(mDims))
        return bad(lastAt, "Num_Runs " + std::to_string(runs) + " exceeds the brick's " + std::to_string(voxelCount(mDims)) + " voxels");
    l = runsLayoutFor(mDims, valueBits, countBits, runs);
    if (offsetBytes != l.offsetBytes)
        return bad(8, "Offset_Bytes " + std::to_string(offsetBytes) + " is not the canonical " + std::to_string(l.offsetBytes));
    QS_RETURN_IF_ERROR(totalSize(l.total, l.data));
    QS_RETURN_IF_ERROR(zeros(offsetsEnd, l.data, "padding after Group_Offsets"));
    uint64_t pos = 0;
    for (uint64_t g = 0; g < l.groups; ++g) {
        const uint64_t at = l.groupOffsets + offsetBytes * g;
        const uint64_t start = loadOffset(mP + at, offsetBytes);
        if (start != pos)
            return bad(at, "Group_Offsets[" + std::to_string(g) + "] = " + std::to_string(start) + ", the columns before it hold " +
                               std::to_string(pos) + " runs");
        for (uint64_t c = g * kGroupBlocks; c < std::min(l.columns, (g + 1) * kGroupBlocks); ++c) {
            const uint64_t n = readBits(mP + l.counts, c * countBits, countBits);
            if (n == 0 || n > mDims.d)
                return bad(l.counts + c * countBits / 8, "column " + std::to_string(c) + " has " + std::to_string(n) +
                                                             " runs, not in [1, " + std::to_string(mDims.d) + "]");
            pos += n;
        }
    }
    if (pos != runs) return bad(lastAt, "the columns hold " + std::to_string(pos) + " runs, Num_Runs is " + std::to_string(runs));
    // Every column's runs: last z ascending to the depth's last, adjacent values different.
    const uint32_t runBits = valueBits + topBits;
    const uint64_t valueMask = valueBits ? ~uint64_t(0) >> (64 - valueBits) : 0;
    uint64_t k = 0;
    for (uint64_t c = 0; c < l.columns; ++c) {
        const uint64_t n = readBits(mP + l.counts, c * countBits, countBits);
        uint64_t prevValue = 0;
        int64_t prevZ = -1;
        for (uint64_t i = 0; i < n; ++i, ++k) {
            const uint64_t field = readBits(mP + l.data, k * runBits, runBits);
            const uint64_t value = field & valueMask, lastZ = field >> valueBits;
            const uint64_t at = l.data + k * runBits / 8;
            if (int64_t(lastZ) <= prevZ || lastZ >= mDims.d)
                return bad(at, "run " + std::to_string(i) + " of column " + std::to_string(c) + " ends at z " + std::to_string(lastZ) +
                                   (lastZ >= mDims.d ? ", past the brick's depth" : ", not above the run before it"));
            if (i && value == prevValue)
                return bad(at, "runs " + std::to_string(i - 1) + " and " + std::to_string(i) + " of column " + std::to_string(c) +
                                   " have the same value " + std::to_string(value));
            if (i + 1 == n && lastZ != mDims.d - 1)
                return bad(at, "the last run of column " + std::to_string(c) + " ends at z " + std::to_string(lastZ) + ", not " +
                                   std::to_string(mDims.d - 1));
            prevValue = value, prevZ = int64_t(lastZ);
        }
    }
    QS_RETURN_IF_ERROR(zeroTail(l.data, runs * runBits, "the padding after the last run"));
    return zeros(l.data + (runs * runBits + 7) / 8, l.total, "the padding after Runs");
}

}  // namespace

Status checkBrick(std::span<const uint8_t> payload, const BrickDims& dims, AttrType type, const std::string& what) {
    const BrickChecker c(payload, dims, type, what);
    if (payload.size() < kHeaderBytes)
        return c.truncated(0, "a brick needs its 16-byte header, " + std::to_string(payload.size()) + " bytes");
    if (dims.w == 0 || dims.h == 0 || dims.d == 0) return c.bad(0, "a brick has no voxel");
    uint64_t blocks = 0;
    const bool overflow = __builtin_mul_overflow(uint64_t(dims.nbx()) * dims.nby(), uint64_t(dims.nbz()), &blocks);
    const uint64_t stored = loadLe<uint64_t>(payload.data());
    if (overflow || stored != blocks)
        return c.bad(0, "Num_Blocks " + std::to_string(stored) + " is not the " + std::to_string(dims.w) + "x" +
                            std::to_string(dims.h) + "x" + std::to_string(dims.d) + " voxels' " +
                            (overflow ? std::string("more than 2^64") : std::to_string(blocks)));
    switch (payload[9]) {
        case uint8_t(PayloadLayout::kBlocks): return c.blocks(blocks);
        case uint8_t(PayloadLayout::kPacked): return c.packed();
        case uint8_t(PayloadLayout::kDictionary): return c.dictionary(blocks);
        case uint8_t(PayloadLayout::kColumnRuns): return c.columnRuns();
        default: return c.bad(9, "Layout " + std::to_string(payload[9]) + " is not 0, 1, 2 or 3");
    }
}

BrickView::BrickView(const uint8_t* payload, const BrickDims& dims, AttrType type)
    : mDims(dims), mType(type), mLayout(PayloadLayout(payload[9])), mOffsetBytes(payload[8]), mBits(payload[10]),
      mSizes(&sizeTable(type)) {
    switch (mLayout) {
        case PayloadLayout::kBlocks: {
            const Layout l = layoutFor(dims, 0);
            mHeaders = payload + l.headers;
            mOffsets = payload + l.groupOffsets;
            mData = payload + align8(l.groupOffsets + (l.groups + 1) * mOffsetBytes);
            break;
        }
        case PayloadLayout::kPacked: mFields = payload + kHeaderBytes; break;
        case PayloadLayout::kColumnRuns: {
            mTopBits = payload[11];
            mCountBits = payload[12];
            const RunsLayout l = runsLayoutFor(dims, mBits, mCountBits, 0);
            mCounts = payload + l.counts;
            mOffsets = payload + l.groupOffsets;
            mFields = payload + align8(l.groupOffsets + (l.groups + 1) * mOffsetBytes);
            break;
        }
        case PayloadLayout::kDictionary: {
            const DictionaryLayout l = dictionaryLayoutFor(dims, loadLe<uint32_t>(payload + 12), 0);
            mFields = payload + l.indices;
            mOffsets = payload + l.entryOffsets;
            mData = payload + align8(l.entryOffsets + (l.entries + 1) * mOffsetBytes);
            break;
        }
    }
}

uint64_t BrickView::entryOffset(uint64_t b) const {
    const uint64_t e = readBits(mFields, b * mBits, mBits);
    return loadOffset(mOffsets + mOffsetBytes * e, mOffsetBytes);
}

uint32_t BrickView::packedValue(uint64_t voxel) const { return uint32_t(readBits(mFields, voxel * mBits, mBits)); }

uint64_t BrickView::firstRun(uint64_t column, uint64_t& count) const {
    const uint64_t g = column / kGroupBlocks;
    uint64_t first = loadOffset(mOffsets + mOffsetBytes * g, mOffsetBytes);
    for (uint64_t c = g * kGroupBlocks; c < column; ++c) first += readBits(mCounts, c * mCountBits, mCountBits);
    count = readBits(mCounts, column * mCountBits, mCountBits);
    return first;
}

namespace {
// The first of runs [first, first + count) whose last z is at least z: the run holding z.
inline uint64_t runIndex(const uint8_t* runs, uint32_t valueBits, uint32_t topBits, uint64_t first, uint64_t count,
                         uint32_t z) {
    const uint32_t runBits = valueBits + topBits;
    uint64_t lo = first, hi = first + count - 1;  // the last run ends at the top
    // The column's runs span a few cache lines: fetch them together rather than one per
    // probe of the search (a random query misses on each).
    {
        const uint8_t* a = runs + (first * runBits) / 8;
        const uint8_t* b = runs + ((first + count) * runBits + 7) / 8;
        for (const uint8_t* p = a; p < b; p += 64) __builtin_prefetch(p);
        __builtin_prefetch(b);
    }
    while (lo < hi) {
        const uint64_t mid = lo + (hi - lo) / 2;
        if (readBits(runs, mid * runBits + valueBits, topBits) >= z) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}
// The value of the run holding z.
inline uint32_t searchRuns(const uint8_t* runs, uint32_t valueBits, uint32_t topBits, uint64_t first, uint64_t count,
                           uint32_t z) {
    return uint32_t(readBits(runs, runIndex(runs, valueBits, topBits, first, count, z) * (valueBits + topBits), valueBits));
}
}  // namespace

uint32_t BrickView::runValue(uint32_t x, uint32_t y, uint32_t z) const {
    // The runs of the column's group of columns, fetched while its counts are summed: a
    // random query then waits for one miss in the runs, not for the counts before it.
    const uint64_t column = uint64_t(y) * mDims.w + x, g = column / kGroupBlocks;
    {
        const uint32_t runBits = mBits + mTopBits;
        const uint64_t a = loadOffset(mOffsets + mOffsetBytes * g, mOffsetBytes);
        const uint64_t b = loadOffset(mOffsets + mOffsetBytes * (g + 1), mOffsetBytes);
        const uint8_t* p = mFields + (a * runBits) / 8;
        const uint8_t* e = mFields + std::min<uint64_t>((b * runBits + 7) / 8, (a * runBits) / 8 + 16 * 64);
        for (; p < e; p += 64) __builtin_prefetch(p);
    }
    uint64_t count = 0;
    const uint64_t first = firstRun(column, count);
    return searchRuns(mFields, mBits, mTopBits, first, count, z);
}

const uint8_t* BrickView::blockData(uint64_t b) const {
    if (mLayout == PayloadLayout::kDictionary) return mData + entryOffset(b) + 1;
    const uint64_t g = b / kGroupBlocks;
    uint64_t off = loadOffset(mOffsets + mOffsetBytes * g, mOffsetBytes);
    for (uint64_t i = g * kGroupBlocks; i < b; ++i) off += mSizes->size[mHeaders[i]];
    return mData + off;
}

void BrickView::columnRuns(uint32_t x, uint32_t y, uint32_t z0, uint32_t z1, std::vector<Run>& out) const {
    out.clear();
    if (mLayout != PayloadLayout::kColumnRuns) {
        for (uint32_t z = z0; z < z1; ++z) {
            const uint32_t v = sample(x, y, z);
            if (!out.empty() && out.back().value == v) out.back().lastZ = z;
            else out.push_back({v, z});
        }
        return;
    }
    uint64_t count = 0;
    const uint64_t first = firstRun(uint64_t(y) * mDims.w + x, count);
    const uint32_t runBits = mBits + mTopBits;
    // The run holding z0, then each run up to the one holding z1 - 1.
    for (uint64_t r = runIndex(mFields, mBits, mTopBits, first, count, z0); r < first + count; ++r) {
        const uint64_t field = readBits(mFields, r * runBits, runBits);
        const uint32_t value = uint32_t(mBits ? field & (~uint64_t(0) >> (64 - mBits)) : 0);
        const uint32_t last = uint32_t(field >> mBits);
        out.push_back({value, std::min(last, z1 - 1)});
        if (last >= z1 - 1) return;
    }
}

void BrickView::decode(uint64_t block, uint32_t (&values)[kBlockVoxels]) const {
    if (mLayout == PayloadLayout::kColumnRuns) {
        const uint32_t nbx = mDims.nbx(), nby = mDims.nby();
        const uint32_t bx = uint32_t(block % nbx), by = uint32_t((block / nbx) % nby), bz = uint32_t(block / (uint64_t(nbx) * nby));
        for (uint32_t i = 0; i < 16; ++i) {
            const uint32_t x = std::min(4 * bx + (i & 3), mDims.w - 1), y = std::min(4 * by + (i >> 2), mDims.h - 1);
            uint64_t count = 0;
            const uint64_t first = firstRun(uint64_t(y) * mDims.w + x, count);
            for (uint32_t lz = 0; lz < 4; ++lz)
                values[i + 16 * lz] = searchRuns(mFields, mBits, mTopBits, first, count, std::min(4 * bz + lz, mDims.d - 1));
        }
        return;
    }
    if (mLayout != PayloadLayout::kPacked) {
        if (mLayout == PayloadLayout::kBlocks) return decodeBlock(mHeaders[block], blockData(block), mType, values);
        const uint8_t* entry = mData + entryOffset(block);
        return decodeBlock(entry[0], entry + 1, mType, values);
    }
    const uint32_t nbx = mDims.nbx(), nby = mDims.nby();
    const uint32_t bx = uint32_t(block % nbx), by = uint32_t((block / nbx) % nby), bz = uint32_t(block / (uint64_t(nbx) * nby));
    for (uint32_t i = 0; i < kBlockVoxels; ++i) {
        const uint32_t x = std::min(4 * bx + (i & 3), mDims.w - 1), y = std::min(4 * by + ((i >> 2) & 3), mDims.h - 1),
                       z = std::min(4 * bz + (i >> 4), mDims.d - 1);
        values[i] = packedValue((uint64_t(z) * mDims.h + y) * mDims.w + x);
    }
}

namespace {

// Value of `bytes` (1, 2 or 4) little-endian bytes.
inline uint32_t wholeValue(const uint8_t* p, uint32_t bytes) {
    if (bytes == 1) return p[0];
    if (bytes == 2) return uint32_t(p[0]) | uint32_t(p[1]) << 8;
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

// A packed brick at whole bytes read directly: blocks from its x-fastest values, columns
// from a z-fastest copy made once (a column's voxels lie a plane apart in the payload).
class WholeBytes {
public:
    WholeBytes(const BrickView& b, unsigned threads) : mDims(b.dims()), mBytes(b.packedBits() / 8), mValues(b.packedData()) {
        const uint64_t plane = uint64_t(mDims.w) * mDims.h;
        mColumns.resize(size_t(plane * mDims.d * mBytes));
        detail::parallelFor(mDims.h, threads, [&](uint64_t y) {
            for (uint32_t z = 0; z < mDims.d; ++z) {
                const uint8_t* row = mValues + ((uint64_t(z) * mDims.h + y) * mDims.w) * mBytes;
                uint8_t* out = mColumns.data() + (y * mDims.w * uint64_t(mDims.d) + z) * mBytes;
                const uint64_t stride = uint64_t(mDims.d) * mBytes;
                if (mBytes == 1)
                    for (uint32_t x = 0; x < mDims.w; ++x) out[x * stride] = row[x];
                else
                    for (uint32_t x = 0; x < mDims.w; ++x)
                        for (uint32_t b = 0; b < mBytes; ++b) out[x * stride + b] = row[uint64_t(x) * mBytes + b];
            }
        });
    }
    uint32_t at(const uint8_t* p) const { return wholeValue(p, mBytes); }
    void block(uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[kBlockVoxels]) const {
        for (uint32_t i = 0; i < kBlockVoxels; ++i) {
            const uint32_t x = std::min(4 * bx + (i & 3), mDims.w - 1), y = std::min(4 * by + ((i >> 2) & 3), mDims.h - 1),
                           z = std::min(4 * bz + (i >> 4), mDims.d - 1);
            v[i] = at(mValues + ((uint64_t(z) * mDims.h + y) * mDims.w + x) * mBytes);
        }
    }
    void column(uint32_t x, uint32_t y, std::vector<Run>& out) const {
        out.clear();
        const uint8_t* p = mColumns.data() + (uint64_t(y) * mDims.w + x) * mDims.d * mBytes;
        if (mBytes == 1) {
            uint32_t z = 0;
            while (z < mDims.d) {
                const uint8_t v = p[z];
                while (z + 1 < mDims.d && p[z + 1] == v) ++z;
                out.push_back({v, z++});
            }
            return;
        }
        for (uint32_t z = 0; z < mDims.d; ++z) {
            const uint32_t v = at(p + uint64_t(z) * mBytes);
            if (!out.empty() && out.back().value == v) out.back().lastZ = z;
            else out.push_back({v, z});
        }
    }

private:
    BrickDims mDims;
    uint32_t mBytes;
    const uint8_t* mValues;
    std::vector<uint8_t> mColumns;
};

}  // namespace

uint32_t largestValue(const BrickView& brick) {
    const BrickDims& d = brick.dims();
    uint32_t largest = 0;
    if (const uint32_t bits = brick.packedBits(); bits && bits % 8 == 0) {
        const uint64_t n = uint64_t(d.w) * d.h * d.d;
        const uint8_t* p = brick.packedData();
        if (bits == 8) return *std::max_element(p, p + n);
        for (uint64_t i = 0; i < n; ++i) largest = std::max(largest, wholeValue(p + i * (bits / 8), bits / 8));
        return largest;
    }
    std::vector<Run> runs;
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            brick.columnRuns(x, y, 0, d.d, runs);
            for (const Run& r : runs) largest = std::max(largest, r.value);
        }
    return largest;
}

Status encodeStoredBrick(const BrickView& brick, std::vector<uint8_t>& payload) try {
    const BrickDims& d = brick.dims();
    std::vector<Run> runs;
    const uint32_t largest = largestValue(brick);
    const uint32_t bytes = largest == 0 ? 0 : largest < 256 ? 1 : largest < 65536 ? 2 : 4;
    payload.assign(size_t(packedSize(d, 8 * bytes)), 0);
    uint8_t* p = payload.data();
    const uint64_t blocks = d.blocks();
    std::memcpy(p, &blocks, 8);
    p[9] = uint8_t(PayloadLayout::kPacked);
    p[10] = uint8_t(8 * bytes);
    if (!bytes) return Status::ok();
    uint8_t* values = p + kHeaderBytes;
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            brick.columnRuns(x, y, 0, d.d, runs);
            uint32_t z = 0;
            for (const Run& r : runs)
                for (; z <= r.lastZ; ++z) {
                    uint8_t* at = values + ((uint64_t(z) * d.h + y) * d.w + x) * bytes;
                    for (uint32_t b = 0; b < bytes; ++b) at[b] = uint8_t(r.value >> (8 * b));
                }
        }
    return Status::ok();
} catch (const std::bad_alloc&) {
    return Status(ErrorCode::kOutOfMemory, "out of memory for a brick's storage form");
}

Status reencodeBrick(const BrickView& brick, unsigned threads, std::vector<uint8_t>& payload) try {
    if (brick.layout() == PayloadLayout::kPacked && brick.packedBits() && brick.packedBits() % 8 == 0) {
        const WholeBytes values(brick, threads);
        const ColumnGather columns = [&](uint32_t x, uint32_t y, std::vector<Run>& out) { values.column(x, y, out); };
        return encodeBrick(
            brick.dims(), brick.type(),
            [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[kBlockVoxels]) { values.block(bx, by, bz, v); },
            threads, payload, kAllLayouts, &columns);
    }
    const ColumnGather columns = [&](uint32_t x, uint32_t y, std::vector<Run>& out) {
        brick.columnRuns(x, y, 0, brick.dims().d, out);
    };
    return encodeBrick(
        brick.dims(), brick.type(),
        [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[kBlockVoxels]) { brick.decode(brick.blockIndex(bx, by, bz), v); },
        threads, payload, kAllLayouts, &columns);
} catch (const std::bad_alloc&) {
    return Status(ErrorCode::kOutOfMemory, "out of memory while re-encoding a brick");
}

}  // namespace qs::detail::brick
