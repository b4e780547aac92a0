// Baseline "block444": the 4×4×4 block codec (Guthe & Goesele 2016 as described in the
// QuadStack paper §7.2); the block format and the choices that are ours are documented
// in block444.h.
//
// Payload (after the baseline header, Kind "B444"); arrays start at multiples of 8:
//
//   offset size                              field
//   0      8                                 Num_Blocks     ceil(w/4)·ceil(h/4)·ceil(d/4)
//   8      1                                 Offset_Bytes   4 when Block_Data_Size < 2^32,
//                                                           else 8
//   9      7                                 Reserved       zero
//   16     Num_Blocks                        Headers        one byte per block
//   pad    (ceil(Num_Blocks/16) + 1) × Offset_Bytes
//                                            Group_Offsets  offset in Block_Data of each
//                                                           group's first block; the last
//                                                           entry is Block_Data_Size
//   pad    Block_Data_Size + 8               Block_Data     payloads in block order, then
//                                                           8 zero bytes
//   zero padding to a multiple of 8
//
// Memory = file payload.
//
// Ray casting (qs/render.h): a DDA over the 4 × 4 × 4 blocks (crossings of the planes at
// multiples of 4); a constant block is one run piece, any other block is decoded once per
// ray visit and walked with the voxel DDA.
#include "block444.h"

#include <algorithm>
#include <cmath>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/detail/bytes.h"
#include "qs/detail/render_kernel.h"

namespace qs::convert::detail {

namespace block444 {

namespace {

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

// S-transform of a 2×2×2 cell: in[z*4 + y*2 + x] -> out[hz*4 + hy*2 + hx] (out[0] the low).
void forward8(const int64_t (&in)[8], int64_t (&out)[8]) {
    int64_t t[8];
    for (int i = 0; i < 8; ++i) t[i] = in[i];
    for (int stride : {1, 2, 4})
        for (int i = 0; i < 8; ++i) {
            if (i & stride) continue;
            const int64_t a = t[i], b = t[i + stride];
            const int64_t h = a - b;
            t[i] = b + (h >> 1);
            t[i + stride] = h;
        }
    for (int i = 0; i < 8; ++i) out[i] = t[i];
}
void inverse8(const int64_t (&in)[8], int64_t (&out)[8]) {
    int64_t t[8];
    for (int i = 0; i < 8; ++i) t[i] = in[i];
    for (int stride : {4, 2, 1})
        for (int i = 0; i < 8; ++i) {
            if (i & stride) continue;
            const int64_t l = t[i], h = t[i + stride];
            const int64_t b = l - (h >> 1);
            t[i] = h + b;
            t[i + stride] = b;
        }
    for (int i = 0; i < 8; ++i) out[i] = t[i];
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

}  // namespace block444

namespace {

using namespace block444;

inline uint64_t align8(uint64_t v) { return (v + 7) & ~uint64_t(7); }

struct BlockLayout {
    uint64_t blocks = 0, groups = 0;
    uint32_t offsetBytes = 4;
    uint64_t headers = 16, groupOffsets = 0, data = 0, dataSize = 0, total = 0;
};
BlockLayout layoutFor(const Dims& d, uint64_t dataSize) {
    BlockLayout l;
    l.blocks = uint64_t((d.w + 3) / 4) * ((d.h + 3) / 4) * ((d.d + 3) / 4);
    l.groups = (l.blocks + kGroupBlocks - 1) / kGroupBlocks;
    l.offsetBytes = dataSize <= UINT32_MAX ? 4 : 8;
    l.groupOffsets = align8(l.headers + l.blocks);
    l.data = align8(l.groupOffsets + (l.groups + 1) * l.offsetBytes);
    l.dataSize = dataSize;
    l.total = align8(l.data + dataSize + kPadBytes);
    return l;
}

class Block444Representation final : public PayloadRepresentation {
public:
    explicit Block444Representation(const RepresentationOptions& o) : PayloadRepresentation("block444", kKindBlock444, o) {}

    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        const uint64_t b = (uint64_t(z >> 2) * mNby + (y >> 2)) * mNbx + (x >> 2);
        return sampleBlock(mHeaders[b], blockData(b), mType, (x & 3) | (y & 3) << 2 | (z & 3) << 4);
    }

    bool supportsRendering() const override { return true; }

protected:
    Status doBuild(const VolumeView& v) override {
        return withValueType(v.type(), [&](auto t) { return buildTyped<decltype(t)>(v); });
    }

    Status doRender(const RenderSettings& s, Image& out) const override {
        using namespace qs::detail::render;
        const ValueTexels texels(s.tf, mType == AttrType::kU32 ? 0 : uint32_t(1) << (8 * attrBytes(mType)));
        renderFrame(s, dims(), out, [&](const Ray& r, const RayRange& rr, const Box& clip, auto& sink) {
            cast(r, rr, clip, texels, sink);
        });
        return Status::ok();
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        qs::detail::ByteReader r(payload, "B444 payload");
        uint64_t blocks = 0;
        uint8_t offsetBytes = 0;
        QS_RETURN_IF_ERROR(r.u64(blocks, "Num_Blocks"));
        QS_RETURN_IF_ERROR(r.u8(offsetBytes, "Offset_Bytes"));
        for (int i = 0; i < 7; ++i) {
            uint8_t z = 0;
            QS_RETURN_IF_ERROR(r.u8(z, "Reserved"));
            if (z) return r.error("Reserved", "must be zero");
        }
        BlockLayout l = layoutFor(desc.dims, 0);
        auto bad = [](const std::string& m) { return Status(ErrorCode::kCorrupt, "B444 payload: " + m); };
        if (blocks != l.blocks) return bad("Num_Blocks " + std::to_string(blocks) + " is not " + std::to_string(l.blocks));
        if (offsetBytes != 4 && offsetBytes != 8) return bad("Offset_Bytes " + std::to_string(offsetBytes) + " is not 4 or 8");
        const uint64_t offsetsEnd = l.groupOffsets + (l.groups + 1) * offsetBytes;
        if (payload.size() < offsetsEnd) return bad("payload too short for its headers and group offsets");
        const uint8_t* p = payload.data();
        const uint64_t dataSize = offsetBytes == 4 ? loadLe<uint32_t>(p + l.groupOffsets + 4 * l.groups)
                                                   : loadLe<uint64_t>(p + l.groupOffsets + 8 * l.groups);
        if (dataSize > payload.size()) return bad("Block_Data_Size " + std::to_string(dataSize) + " exceeds the payload");
        l = layoutFor(desc.dims, dataSize);
        if (offsetBytes != l.offsetBytes)
            return bad("Offset_Bytes " + std::to_string(offsetBytes) + " is not the canonical " + std::to_string(l.offsetBytes));
        if (payload.size() != l.total)
            return bad("payload is " + std::to_string(payload.size()) + " bytes, expected " + std::to_string(l.total));
        const SizeTable& sizes = sizeTable(desc.type);
        uint64_t pos = 0;
        for (uint64_t g = 0; g < l.groups; ++g) {
            const uint64_t start = offsetBytes == 4 ? loadLe<uint32_t>(p + l.groupOffsets + 4 * g)
                                                    : loadLe<uint64_t>(p + l.groupOffsets + 8 * g);
            if (start != pos)
                return bad("Group_Offsets[" + std::to_string(g) + "] = " + std::to_string(start) + ", the blocks before it end at " +
                           std::to_string(pos));
            for (uint64_t b = g * kGroupBlocks; b < std::min(l.blocks, (g + 1) * kGroupBlocks); ++b) {
                const uint16_t s = sizes.size[p[l.headers + b]];
                if (s == kInvalidSize)
                    return bad("block " + std::to_string(b) + " has invalid header 0x" + hex(p[l.headers + b]));
                pos += s;
            }
        }
        if (pos != dataSize) return bad("the blocks end at " + std::to_string(pos) + ", Block_Data_Size is " + std::to_string(dataSize));
        for (uint64_t i = 0; i < kPadBytes; ++i)
            if (p[l.data + dataSize + i]) return bad("the padding after Block_Data is not zero");
        adopt(std::vector<uint8_t>(payload.begin(), payload.end()), desc.dims, desc.type);
        return Status::ok();
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        withValueType(desc().type, [&](auto t) {
            using T = decltype(t);
            T* o = static_cast<T*>(out);
            const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
            const uint32_t bz0 = box.z0 / 4, bz1 = (box.z1 + 3) / 4;
            qs::detail::parallelFor(bz1 - bz0, options().threads, [&](uint64_t i) {
                const uint32_t bz = bz0 + uint32_t(i);
                uint32_t v[kBlockVoxels];
                for (uint32_t by = box.y0 / 4; by < (box.y1 + 3) / 4; ++by)
                    for (uint32_t bx = box.x0 / 4; bx < (box.x1 + 3) / 4; ++bx) {
                        const uint64_t b = (uint64_t(bz) * mNby + by) * mNbx + bx;
                        decodeBlock(mHeaders[b], blockData(b), desc().type, v);
                        const uint32_t x0 = std::max(box.x0, 4 * bx), x1 = std::min(box.x1, 4 * bx + 4);
                        const uint32_t y0 = std::max(box.y0, 4 * by), y1 = std::min(box.y1, 4 * by + 4);
                        const uint32_t z0 = std::max(box.z0, 4 * bz), z1 = std::min(box.z1, 4 * bz + 4);
                        for (uint32_t z = z0; z < z1; ++z)
                            for (uint32_t y = y0; y < y1; ++y)
                                for (uint32_t x = x0; x < x1; ++x)
                                    o[(uint64_t(z - box.z0) * bh + (y - box.y0)) * bw + (x - box.x0)] =
                                        T(v[(x & 3) | (y & 3) << 2 | (z & 3) << 4]);
                    }
            });
        });
        return Status::ok();
    }

private:
    template <typename Sink>
    void cast(const qs::detail::render::Ray& r, const qs::detail::render::RayRange& rr, const Box& clip,
              const qs::detail::render::ValueTexels& texels, Sink& sink) const {
        using namespace qs::detail::render;
        const int64_t c0[3] = {clip.x0, clip.y0, clip.z0}, c1[3] = {clip.x1, clip.y1, clip.z1};
        int64_t b[3], blo[3], bhi[3];
        float next[3];
        for (int a = 0; a < 3; ++a) {
            blo[a] = c0[a] >> 2, bhi[a] = ((c1[a] - 1) >> 2) + 1;
            b[a] = std::clamp(slabAfter(r, a, rr.tIn), c0[a], c1[a] - 1) >> 2;
            next[a] = planeT(r, a, 4 * (b[a] + (r.pos[a] ? 1 : 0)));
        }
        uint32_t vals[kBlockVoxels];
        float t = rr.tIn;
        for (;;) {
            const float te = std::min(std::min(next[0], next[1]), std::min(next[2], rr.tOut));
            if (te > t) {
                const uint64_t bi = (uint64_t(b[2]) * mNby + uint64_t(b[1])) * mNbx + uint64_t(b[0]);
                const uint8_t header = mHeaders[bi];
                if (modeOf(header) == Mode::kConstant) {
                    const uint32_t v = sampleBlock(header, blockData(bi), mType, 0);
                    if (sink.add(v, texels(v), t, te, [&] {
                            return voxelEntryAxis(r, slabAfter(r, 0, t), slabAfter(r, 1, t), slabAfter(r, 2, t), t);
                        }))
                        return;
                } else {
                    decodeBlock(header, blockData(bi), mType, vals);
                    int64_t v0[3], v1[3];
                    for (int a = 0; a < 3; ++a) v0[a] = std::max(4 * b[a], c0[a]), v1[a] = std::min(4 * b[a] + 4, c1[a]);
                    const bool finished = voxelDda(
                        r, v0, v1, t, te, sink,
                        [&](int64_t x, int64_t y, int64_t z) { return vals[(x & 3) | (y & 3) << 2 | (z & 3) << 4]; }, texels);
                    if (finished) return;
                }
            }
            if (te >= rr.tOut) return;
            const int a = next[0] == te ? 0 : next[1] == te ? 1 : 2;
            b[a] += r.pos[a] ? 1 : -1;
            if (b[a] < blo[a] || b[a] >= bhi[a]) return;
            next[a] = planeT(r, a, 4 * (b[a] + (r.pos[a] ? 1 : 0)));
            t = te;
        }
    }

    static std::string hex(uint8_t v) {
        static const char* k = "0123456789abcdef";
        return {k[v >> 4], k[v & 15]};
    }

    template <typename T>
    Status buildTyped(const VolumeView& v) {
        const Dims& d = v.dims();
        const uint32_t nbx = (d.w + 3) / 4, nby = (d.h + 3) / 4, nbz = (d.d + 3) / 4;
        const uint64_t blocks = uint64_t(nbx) * nby * nbz;
        const AttrType type = v.type();
        // Chunks of whole groups, encoded in parallel, then concatenated in block order.
        constexpr uint64_t kChunkBlocks = 256 * kGroupBlocks;
        const uint64_t chunks = (blocks + kChunkBlocks - 1) / kChunkBlocks;
        std::vector<std::vector<uint8_t>> data(chunks);
        std::vector<uint8_t> headers;
        try {
            headers.assign(size_t(blocks), 0);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate block headers"};
        }
        qs::detail::parallelFor(chunks, options().threads, [&](uint64_t c) {
            uint32_t vals[kBlockVoxels];
            for (uint64_t b = c * kChunkBlocks; b < std::min(blocks, (c + 1) * kChunkBlocks); ++b) {
                const uint32_t bx = uint32_t(b % nbx), by = uint32_t((b / nbx) % nby), bz = uint32_t(b / (uint64_t(nbx) * nby));
                for (uint32_t lz = 0; lz < 4; ++lz)
                    for (uint32_t ly = 0; ly < 4; ++ly) {
                        const uint64_t z = std::min(4 * bz + lz, d.d - 1), y = std::min(4 * by + ly, d.h - 1);
                        const uint8_t* row = v.data() + (z * d.h + y) * d.w * sizeof(T);
                        for (uint32_t lx = 0; lx < 4; ++lx)
                            vals[lx + 4 * ly + 16 * lz] = loadLe<T>(row + std::min(4 * bx + lx, d.w - 1) * sizeof(T));
                    }
                headers[b] = encodeBlock(vals, type, data[c]);
            }
        });
        uint64_t dataSize = 0;
        for (const auto& c : data) dataSize += c.size();
        const BlockLayout l = layoutFor(d, dataSize);
        std::vector<uint8_t> payload;
        try {
            payload.assign(size_t(l.total), 0);
        } catch (const std::bad_alloc&) {
            return {ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(l.total) + " bytes for the block codec"};
        }
        uint8_t* p = payload.data();
        storeLe<uint64_t>(p, blocks);
        p[8] = uint8_t(l.offsetBytes);
        std::memcpy(p + l.headers, headers.data(), headers.size());
        uint64_t pos = 0;
        for (const auto& c : data) {
            std::memcpy(p + l.data + pos, c.data(), c.size());
            pos += c.size();
        }
        const SizeTable& sizes = sizeTable(type);
        pos = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
            if (b % kGroupBlocks == 0) std::memcpy(p + l.groupOffsets + (b / kGroupBlocks) * l.offsetBytes, &pos, l.offsetBytes);
            pos += sizes.size[headers[b]];
        }
        std::memcpy(p + l.groupOffsets + l.groups * l.offsetBytes, &pos, l.offsetBytes);
        adopt(std::move(payload), d, type);
        return Status::ok();
    }

    const uint8_t* blockData(uint64_t b) const {
        const uint64_t g = b / kGroupBlocks;
        uint64_t off = mL.offsetBytes == 4 ? loadLe<uint32_t>(mGroupOffsets + 4 * g) : loadLe<uint64_t>(mGroupOffsets + 8 * g);
        const uint16_t* sizes = mSizes->size;
        for (uint64_t i = g * kGroupBlocks; i < b; ++i) off += sizes[mHeaders[i]];
        return mData + off;
    }

    void adopt(std::vector<uint8_t> payload, const Dims& d, AttrType type) {
        mPayload = std::move(payload);
        mL = layoutFor(d, 0);
        mL.offsetBytes = mPayload[8];
        mL.groupOffsets = align8(mL.headers + mL.blocks);
        mL.data = align8(mL.groupOffsets + (mL.groups + 1) * mL.offsetBytes);
        mNbx = (d.w + 3) / 4;
        mNby = (d.h + 3) / 4;
        mHeaders = mPayload.data() + mL.headers;
        mGroupOffsets = mPayload.data() + mL.groupOffsets;
        mData = mPayload.data() + mL.data;
        mType = type;
        mSizes = &sizeTable(type);
    }

    BlockLayout mL;
    uint64_t mNbx = 0, mNby = 0;
    const uint8_t* mHeaders = nullptr;
    const uint8_t* mGroupOffsets = nullptr;
    const uint8_t* mData = nullptr;
    const SizeTable* mSizes = nullptr;
    AttrType mType = AttrType::kU8;
};

}  // namespace

std::unique_ptr<Representation> makeBlock444Representation(const RepresentationOptions& options) {
    return std::make_unique<Block444Representation>(options);
}

}  // namespace qs::convert::detail
