// The Rice heightfield codec (codec 5, format-spec/codec-rice.md): encoder, validator and
// block-wise decoder. The random-access sampler is inline in qs/detail/rice_codec.h.
//
// Encoder choices, per heightfield: codes relative to their minimum (Base_Bits = bits of
// the range); per block, the minimum predictor and (where the range allows 32-bit
// arithmetic) the bilinear one, each with the Rice parameter that minimises its bits,
// and the cheaper of the two; the anchor grid only when it saves more than it costs; the
// group size (1..16 blocks) that gives the smallest payload.
#include "qs/detail/rice_codec.h"

#include <algorithm>
#include <bit>
#include <string>

#include "qs/codec.h"

namespace qs::detail {

namespace {

using layout::Rect;

uint32_t bitsFor(uint64_t v) { return v ? uint32_t(64 - std::countl_zero(v)) : 0u; }

Status corrupt(const std::string& what) { return {ErrorCode::kCorrupt, "rice heightfield: " + what}; }

// LSB-first bit writer into 32-bit words.
class BitWriter {
public:
    explicit BitWriter(std::vector<uint32_t>& words) : mWords(words) {}
    void put(uint64_t value, uint32_t bits) {  // bits <= 32
        if (!bits) return;
        mAcc |= (value & lowMask(bits)) << mFill;
        mFill += bits;
        if (mFill >= 32) {
            mWords.push_back(uint32_t(mAcc));
            mAcc >>= 32;
            mFill -= 32;
        }
    }
    void zeros(uint64_t n) {
        for (; n >= 32; n -= 32) put(0, 32);
        put(0, uint32_t(n));
    }
    void alignWord() {
        if (mFill) {
            mWords.push_back(uint32_t(mAcc));
            mAcc = 0;
            mFill = 0;
        }
    }

private:
    std::vector<uint32_t>& mWords;
    uint64_t mAcc = 0;
    uint32_t mFill = 0;
};

struct Geometry {
    uint32_t p, B, w, h, bw, bh;
    uint32_t pw(uint32_t bx) const { return std::min(B, w - bx * B); }
    uint32_t ph(uint32_t by) const { return std::min(B, h - by * B); }
    uint64_t anchors() const { return uint64_t(bw + 1) * (bh + 1); }
};

Geometry geometry(uint32_t w, uint32_t h, uint32_t p) { return {p, 1u << p, w, h, blockCount(w, p), blockCount(h, p)}; }

// One block's coding: predictor, Rice parameter, base and its size in bits (head included).
struct Choice {
    uint32_t mode = 0, k = kRiceZeroBlock, base = 0;
    uint64_t bits = 0;
};

// Bits of the residuals z (head excluded) under parameter k; k = kRiceZeroBlock needs all
// zero. Every z < 2^32.
uint64_t riceBits(const std::vector<uint32_t>& z, uint32_t k) {
    uint64_t bits = uint64_t(z.size()) * (k + 1);
    for (uint32_t v : z) bits += uint64_t(v) >> k;
    return bits;
}

// The cheapest parameter for z: the zero block when all are zero, else the best k near
// log2 of the mean (the optimum of a geometric distribution) and the fixed-width k.
std::pair<uint32_t, uint64_t> bestK(const std::vector<uint32_t>& z) {
    uint64_t sum = 0;
    uint32_t mx = 0;
    for (uint32_t v : z) sum += v, mx = std::max(mx, v);
    if (mx == 0) return {kRiceZeroBlock, 0};
    const uint32_t around = bitsFor(sum / z.size());
    uint32_t best = bitsFor(mx);
    uint64_t bestBits = riceBits(z, best);
    for (uint32_t k = around > 2 ? around - 2 : 0; k <= std::min(kRiceMaxK, around + 1); ++k) {
        const uint64_t b = riceBits(z, k);
        if (b < bestBits) best = k, bestBits = b;
    }
    return {best, bestBits};
}

uint32_t anchorAt(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t i, uint32_t j) {
    const uint32_t x = uint32_t(std::min<uint64_t>(uint64_t(i) * g.B, g.w - 1));
    const uint32_t y = uint32_t(std::min<uint64_t>(uint64_t(j) * g.B, g.h - 1));
    return codes[size_t(y) * g.w + x] - codeBase;
}

// The residuals of block (bx, by) in Morton order: mode 0 against `base`, mode 1 against
// the bilinear prediction, zigzag-mapped.
void residuals(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t bx, uint32_t by,
               uint32_t mode, uint32_t base, const uint32_t* a, std::vector<uint32_t>& z) {
    z.clear();
    const uint32_t pw = g.pw(bx), ph = g.ph(by);
    for (uint32_t m = 0; m < g.B * g.B; ++m) {
        uint32_t u, v;
        demorton(m, u, v);
        if (u >= pw || v >= ph) continue;
        const uint32_t c = codes[size_t(by * g.B + v) * g.w + size_t(bx) * g.B + u] - codeBase;
        z.push_back(mode ? zigzag(c - bilinear(a[0], a[1], a[2], a[3], u, v, g.p)) : c - base);
    }
}

struct Plan {
    RiceInfo info;
    std::vector<Choice> blocks;
    std::vector<uint32_t> anchors;
    uint64_t totalWords = UINT64_MAX;
};

// Payload words for group size 2^info.groupLog2 (sets info.prefixBits).
uint64_t planWords(const Geometry& g, const std::vector<Choice>& blocks, RiceInfo& info) {
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    uint64_t maxPrefix = 0, dataWords = 0;
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            uint64_t bits = 0;
            for (uint32_t bx = gx * G; bx < std::min(g.bw, (gx + 1) * G); ++bx) {
                maxPrefix = std::max(maxPrefix, bits);
                bits += blocks[size_t(by) * g.bw + bx].bits;
            }
            dataWords += (bits + 31) / 32;
        }
    info.prefixBits = bitsFor(maxPrefix);
    if (info.prefixBits > kRiceMaxPrefixBits) return UINT64_MAX;
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;
    const uint64_t anchorWords = info.hasAnchors ? (g.anchors() * info.baseBits + 31) / 32 : 0;
    return info.headerWords() + groups * info.groupWords() + anchorWords + dataWords + kRiceGuardBytes / 4;
}

Plan makePlan(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits,
              bool quantized) {
    Plan plan;
    plan.info.baseBits = baseBits;
    plan.info.quantized = quantized;
    const uint64_t nBlocks = uint64_t(g.bw) * g.bh;
    const bool allowBilinear = baseBits > 0 && baseBits + 2 * g.p <= 31;
    std::vector<Choice> minimum(nBlocks), bilin;
    std::vector<uint32_t> anchors;
    if (allowBilinear) {
        bilin.resize(nBlocks);
        anchors.resize(g.anchors());
        for (uint32_t j = 0; j <= g.bh; ++j)
            for (uint32_t i = 0; i <= g.bw; ++i) anchors[size_t(j) * (g.bw + 1) + i] = anchorAt(codes, g, codeBase, i, j);
    }
    std::vector<uint32_t> z;
    z.reserve(size_t(g.B) * g.B);
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t bx = 0; bx < g.bw; ++bx) {
            const size_t k = size_t(by) * g.bw + bx;
            uint32_t lo = UINT32_MAX;
            for (uint32_t v = 0; v < g.ph(by); ++v) {
                const uint32_t* row = codes.data() + size_t(by * g.B + v) * g.w + size_t(bx) * g.B;
                for (uint32_t u = 0; u < g.pw(bx); ++u) lo = std::min(lo, row[u] - codeBase);
            }
            residuals(codes, g, codeBase, bx, by, 0, lo, nullptr, z);
            auto [k0, b0] = bestK(z);
            minimum[k] = {0, k0, lo, kRiceKBits + baseBits + b0};
            if (allowBilinear) {
                const size_t s = g.bw + 1;
                const uint32_t a[4] = {anchors[by * s + bx], anchors[by * s + bx + 1], anchors[(by + 1) * s + bx],
                                       anchors[(by + 1) * s + bx + 1]};
                residuals(codes, g, codeBase, bx, by, 1, 0, a, z);
                auto [k1, b1] = bestK(z);
                bilin[k] = {1, k1, 0, kRiceKBits + b1};
            }
        }
    // Without anchors: every block uses the minimum, without a mode bit.
    uint64_t plain = 0, mixed = 0;
    for (size_t k = 0; k < nBlocks; ++k) {
        plain += minimum[k].bits;
        if (allowBilinear) mixed += 1 + std::min(minimum[k].bits, bilin[k].bits);
    }
    plan.info.hasAnchors = allowBilinear && mixed + g.anchors() * baseBits + 31 < plain;
    plan.blocks = minimum;
    if (plan.info.hasAnchors) {
        plan.anchors = std::move(anchors);
        for (size_t k = 0; k < nBlocks; ++k) {
            plan.blocks[k] = bilin[k].bits < minimum[k].bits ? bilin[k] : minimum[k];
            plan.blocks[k].bits += 1;
        }
    }
    for (uint32_t gl = 0; gl <= kRiceMaxGroupLog2; ++gl) {
        RiceInfo info = plan.info;
        info.groupLog2 = gl;
        const uint64_t words = planWords(g, plan.blocks, info);
        if (words < plan.totalWords) {
            plan.totalWords = words;
            plan.info.groupLog2 = gl;
            plan.info.prefixBits = info.prefixBits;
        }
        if ((1u << gl) >= g.bw) break;
    }
    return plan;
}

}  // namespace

uint64_t riceEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block) {
    // A block never costs more than its fixed-width coding (k = bits of its largest
    // residual, every quotient 0): head (1 + 6 + 32 bits) and 33 bits per residual. With
    // one block per group: a data-offset word, a prefix word and a padding word per block.
    const Geometry g = geometry(w, h, log2Block);
    const uint64_t blocks = uint64_t(g.bw) * g.bh;
    const uint64_t anchorWords = (g.anchors() * (31 - 2 * log2Block) + 31) / 32;
    const uint64_t dataWords = (uint64_t(w) * h * 33 + 31) / 32 + 3 * blocks;
    return 4 * (kRiceHeaderWords + kRiceQuantWords + 2 * blocks + anchorWords + dataWords) + kRiceGuardBytes;
}

Status riceEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                  uint32_t step, uint32_t top, std::vector<uint8_t>& out) {
    if (log2Block < kBlockMinLog2 || log2Block > kBlockMaxLog2)
        return {ErrorCode::kInvalidArgument, "block size must be 4, 8 or 16"};
    const Geometry g = geometry(w, h, log2Block);
    uint32_t range = 0;
    for (uint32_t c : codes) range = std::max(range, c - codeBase);
    const bool quantized = step > 1;
    const Plan plan = makePlan(codes, g, codeBase, bitsFor(range), quantized);
    if (plan.totalWords >= (uint64_t(1) << 32))
        return {ErrorCode::kLimitExceeded, "rice heightfield payload exceeds the 2^32-word addressing of the codec"};
    const RiceInfo& info = plan.info;
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;

    std::vector<uint32_t> words;
    words.reserve(size_t(plan.totalWords));
    words.push_back(info.pack());
    words.push_back(h);
    words.push_back(uint32_t(info.headerWords() + groups * info.groupWords()));  // Anchor_Offset
    words.push_back(groupsPerRow * info.groupWords());                            // Row_Stride
    words.push_back(info.groupWords());                                           // Group_Stride
    if (quantized) {
        words.push_back(step);
        words.push_back(top);
    }
    // Group records: data offsets and prefixes follow from the block sizes.
    std::vector<size_t> recordAt(groups);
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            recordAt[size_t(by) * groupsPerRow + gx] = words.size();
            words.push_back(0);
            BitWriter bw(words);
            uint64_t prefix = 0;
            for (uint32_t slot = 0; slot < G; ++slot) {
                const uint32_t bx = gx * G + slot;
                bw.put(bx < g.bw ? prefix : 0, info.prefixBits);
                if (bx < g.bw) prefix += plan.blocks[size_t(by) * g.bw + bx].bits;
            }
            bw.alignWord();
        }
    if (info.hasAnchors) {
        BitWriter bw(words);
        for (uint32_t a : plan.anchors) bw.put(a, info.baseBits);
        bw.alignWord();
    }
    std::vector<uint32_t> z;
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            words[recordAt[size_t(by) * groupsPerRow + gx]] = uint32_t(words.size());
            BitWriter bw(words);
            for (uint32_t bx = gx * G; bx < std::min(g.bw, (gx + 1) * G); ++bx) {
                const Choice& b = plan.blocks[size_t(by) * g.bw + bx];
                bw.put(b.mode, info.hasAnchors);
                bw.put(b.k, kRiceKBits);
                if (!b.mode) bw.put(b.base, info.baseBits);
                if (b.k == kRiceZeroBlock) continue;
                const size_t s = g.bw + 1;
                uint32_t a[4] = {};
                if (b.mode)
                    a[0] = plan.anchors[by * s + bx], a[1] = plan.anchors[by * s + bx + 1],
                    a[2] = plan.anchors[(by + 1) * s + bx], a[3] = plan.anchors[(by + 1) * s + bx + 1];
                residuals(codes, g, codeBase, bx, by, b.mode, b.base, a, z);
                for (uint32_t v : z) bw.put(v, b.k);
                for (uint32_t v : z) {
                    bw.zeros(uint64_t(v) >> b.k);
                    bw.put(1, 1);
                }
            }
            bw.alignWord();
        }
    words.push_back(0);  // guard
    words.push_back(0);
    const size_t at = out.size();
    out.resize(at + words.size() * 4);
    std::memcpy(out.data() + at, words.data(), words.size() * 4);
    return Status::ok();
}

Status riceValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                    uint32_t h, HeightfieldPayloadStats* stats) {
    namespace H = rice_header;
    const uint32_t p = rec.param;
    if (p < kBlockMinLog2 || p > kBlockMaxLog2)
        return corrupt("record parameter (log2 of the block size) is " + std::to_string(p) + ", expected 2, 3 or 4");
    if (size % 4) return corrupt("payload size " + std::to_string(size) + " is not a multiple of 4");
    const uint64_t nWords = size / 4;
    if (nWords < kRiceHeaderWords) return corrupt("payload of " + std::to_string(size) + " bytes has no header");
    const uint32_t word0 = loadLe32(payload + 4 * H::Layout_Info);
    if (word0 & RiceInfo::kReservedMask) return corrupt("reserved bits of Layout_Info are set");
    const RiceInfo info = RiceInfo::unpack(word0);
    if (info.baseBits > 32) return corrupt("Base_Bits is " + std::to_string(info.baseBits) + " (at most 32)");
    if (info.prefixBits > kRiceMaxPrefixBits)
        return corrupt("Prefix_Bits is " + std::to_string(info.prefixBits) + " (at most 24)");
    if (info.groupLog2 > kRiceMaxGroupLog2)
        return corrupt("Group_Log2 is " + std::to_string(info.groupLog2) + " (at most 4)");
    if (info.hasAnchors && (info.baseBits == 0 || info.baseBits + 2 * p > 31))
        return corrupt("anchors with Base_Bits " + std::to_string(info.baseBits) + " and blocks of " +
                       std::to_string(1u << p) + " (needs 1 <= Base_Bits <= " + std::to_string(31 - 2 * p) + ")");
    if (loadLe32(payload + 4 * H::Height) != h)
        return corrupt("Height is " + std::to_string(loadLe32(payload + 4 * H::Height)) + ", the domain has " +
                       std::to_string(h) + " rows");
    const uint32_t headerWords = info.headerWords();
    if (nWords < headerWords) return corrupt("payload of " + std::to_string(size) + " bytes has no quantisation words");
    if (info.quantized && loadLe32(payload + 4 * H::Step) == 0) return corrupt("quantisation Step is 0");

    const Geometry g = geometry(w, h, p);
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;
    const uint64_t groupWords = info.groupWords();
    if (groups > nWords || headerWords + groups * groupWords > nWords)
        return corrupt(std::to_string(groups) + " group records of " + std::to_string(groupWords) +
                       " words do not fit in " + std::to_string(size) + " bytes");
    const uint64_t anchorOffset = headerWords + groups * groupWords;
    if (loadLe32(payload + 4 * H::Row_Stride) != uint64_t(groupsPerRow) * groupWords)
        return corrupt("Row_Stride is " + std::to_string(loadLe32(payload + 4 * H::Row_Stride)) + ", expected " +
                       std::to_string(uint64_t(groupsPerRow) * groupWords));
    if (loadLe32(payload + 4 * H::Group_Stride) != groupWords)
        return corrupt("Group_Stride is " + std::to_string(loadLe32(payload + 4 * H::Group_Stride)) + ", expected " +
                       std::to_string(groupWords));
    if (loadLe32(payload + 4 * H::Anchor_Offset) != anchorOffset)
        return corrupt("Anchor_Offset is " + std::to_string(loadLe32(payload + 4 * H::Anchor_Offset)) +
                       ", expected " + std::to_string(anchorOffset));
    uint64_t anchorWords = 0;
    if (info.hasAnchors) {
        if (g.anchors() > nWords * 32) return corrupt("the anchor grid does not fit in the payload");
        anchorWords = (g.anchors() * info.baseBits + 31) / 32;
    }
    const uint64_t dataStart = anchorOffset + anchorWords;
    if (dataStart + kRiceGuardBytes / 4 > nWords) return corrupt("payload ends inside the anchor grid");
    const uint64_t limitBit = (nWords - kRiceGuardBytes / 4) * 32;  // block data ends at or before it

    auto zeroTail = [&](uint64_t from, uint64_t toWord) {
        for (uint64_t b = from; b < toWord * 32;) {
            const uint32_t n = uint32_t(std::min<uint64_t>(32, toWord * 32 - b));
            if (readBits(payload, b, n)) return false;
            b += n;
        }
        return true;
    };
    if (info.hasAnchors && !zeroTail(anchorOffset * 32 + g.anchors() * info.baseBits, dataStart))
        return corrupt("padding after the anchor grid is not zero");

    HeightfieldPayloadStats st;
    uint64_t cursor = dataStart;
    uint64_t headBits = 0;
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            const uint64_t index = uint64_t(by) * groupsPerRow + gx;
            const uint64_t recWord = headerWords + index * groupWords;
            const uint32_t offset = loadLe32(payload + 4 * recWord);
            if (offset != cursor)
                return corrupt("group " + std::to_string(index) + " data offset is " + std::to_string(offset) +
                               ", expected " + std::to_string(cursor));
            const uint64_t groupBit = cursor * 32;
            uint64_t bit = groupBit;
            for (uint32_t slot = 0; slot < G; ++slot) {
                const uint32_t bx = gx * G + slot;
                const uint64_t prefix =
                    readBits(payload, (recWord + 1) * 32 + uint64_t(slot) * info.prefixBits, info.prefixBits);
                if (bx >= g.bw) {
                    if (prefix) return corrupt("unused prefix slot " + std::to_string(slot) + " of a group is not zero");
                    continue;
                }
                const std::string where = "block (" + std::to_string(bx) + ", " + std::to_string(by) + ")";
                if (groupBit + prefix != bit)
                    return corrupt(where + " prefix is " + std::to_string(prefix) + ", expected " +
                                   std::to_string(bit - groupBit));
                // The head is read with one 8-byte load at bit / 8, inside the guard.
                if (bit + info.hasAnchors + kRiceKBits > limitBit)
                    return corrupt(where + " starts past the end of the payload");
                const RiceBlockHead head = riceBlockHead(payload, bit, info);
                if (bit + head.bits > limitBit) return corrupt(where + " head ends past the end of the payload");
                if (head.k > kRiceZeroBlock)
                    return corrupt(where + " has K " + std::to_string(head.k) + " (at most 33)");
                bit += head.bits;
                headBits += head.bits;
                ++st.blocks;
                st.blocksBilinear += head.mode;
                if (head.k == kRiceZeroBlock) {
                    ++st.blocksFlat;
                    continue;
                }
                const uint64_t n = uint64_t(g.pw(bx)) * g.ph(by);
                bit += n * head.k;
                if (bit > limitBit) return corrupt(where + " low bits end past the payload");
                // The unary part: n ones; a quotient q must keep q·2^K + low below 2^32.
                const uint64_t qLimit = uint64_t(1) << (32 - head.k);
                uint64_t ones = 0, q = 0;
                while (ones < n) {
                    if (bit >= limitBit) return corrupt(where + " quotients end past the payload");
                    const uint32_t take = uint32_t(std::min<uint64_t>(56, limitBit - bit));
                    const uint64_t v = readBits(payload, bit, take);
                    const uint32_t t = v ? uint32_t(std::countr_zero(v)) : take;
                    q += t;
                    if (q >= qLimit)
                        return corrupt(where + " has a quotient of at least " + std::to_string(q) +
                                       " (its residual exceeds 32 bits)");
                    bit += t;
                    if (v) {
                        ++bit;
                        ++ones;
                        q = 0;
                    }
                }
            }
            const uint64_t end = (bit + 31) / 32;
            if (!zeroTail(bit, end)) return corrupt("padding after the data of group " + std::to_string(index) + " is not zero");
            cursor = end;
        }
    if (cursor + kRiceGuardBytes / 4 != nWords)
        return corrupt("payload is " + std::to_string(size) + " bytes, its layout needs " +
                       std::to_string((cursor + kRiceGuardBytes / 4) * 4));
    if (loadLe32(payload + 4 * cursor) || loadLe32(payload + 4 * cursor + 4)) return corrupt("guard bytes are not zero");
    if (stats) {
        st.samples = uint64_t(w) * h;
        st.totalBytes = size;
        st.headerBytes = anchorOffset * 4 + headBits / 8;
        st.anchorBytes = anchorWords * 4;
        st.residualBytes = (cursor - dataStart) * 4 - headBits / 8;
        st.guardBytes = kRiceGuardBytes;
        *stats = st;
    }
    return Status::ok();
}

void riceDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                    const Rect& r, uint32_t* out) {
    namespace H = rice_header;
    const RiceInfo info = RiceInfo::unpack(loadLe32(payload + 4 * H::Layout_Info));
    const Geometry g = geometry(w, h, rec.param);
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t anchorBit = uint64_t(loadLe32(payload + 4 * H::Anchor_Offset)) * 32;
    const uint32_t step = info.quantized ? loadLe32(payload + 4 * H::Step) : 1;
    const uint32_t top = info.quantized ? loadLe32(payload + 4 * H::Top) : UINT32_MAX;
    const uint32_t bb = info.baseBits;
    auto anchor = [&](uint32_t i, uint32_t j) {
        return uint32_t(readBits(payload, anchorBit + (uint64_t(j) * (g.bw + 1) + i) * bb, bb));
    };
    for (uint32_t by = r.y0 >> g.p; by <= (r.y0 + r.h - 1) >> g.p; ++by) {
        const uint32_t ph = g.ph(by);
        for (uint32_t bx = r.x0 >> g.p; bx <= (r.x0 + r.w - 1) >> g.p; ++bx) {
            const uint32_t pw = g.pw(bx);
            const uint64_t recWord = info.headerWords() + (uint64_t(by) * groupsPerRow + (bx >> info.groupLog2)) * info.groupWords();
            const uint64_t prefix =
                readBits(payload, (recWord + 1) * 32 + uint64_t(bx & (G - 1)) * info.prefixBits, info.prefixBits);
            const uint64_t start = uint64_t(loadLe32(payload + 4 * recWord)) * 32 + prefix;
            const RiceBlockHead head = riceBlockHead(payload, start, info);
            uint32_t a00 = 0, a10 = 0, a01 = 0, a11 = 0;
            if (head.mode) a00 = anchor(bx, by), a10 = anchor(bx + 1, by), a01 = anchor(bx, by + 1), a11 = anchor(bx + 1, by + 1);
            const uint64_t lowAt = start + head.bits;
            const uint32_t k = head.k == kRiceZeroBlock ? 0 : head.k;
            uint64_t unary = lowAt + uint64_t(pw) * ph * k;
            uint32_t rank = 0;
            for (uint32_t m = 0; m < g.B * g.B; ++m) {
                uint32_t u, v;
                demorton(m, u, v);
                if (u >= pw || v >= ph) continue;
                uint32_t res = 0;
                if (head.k != kRiceZeroBlock) {
                    // Sequential: the quotient is the run of zeros before the next one.
                    uint32_t q = 0;
                    for (;;) {
                        const uint64_t bits = readBits(payload, unary, 56);
                        if (bits) {
                            const uint32_t t = uint32_t(std::countr_zero(bits));
                            q += t;
                            unary += t + 1;
                            break;
                        }
                        q += 56;
                        unary += 56;
                    }
                    const uint32_t z =
                        uint32_t((uint64_t(q) << k) | readBits(payload, lowAt + uint64_t(rank) * k, k));
                    res = head.mode ? unzigzag(z) : z;
                }
                ++rank;
                const uint32_t x = bx * g.B + u, y = by * g.B + v;
                if (x < r.x0 || x >= r.x0 + r.w || y < r.y0 || y >= r.y0 + r.h) continue;
                const uint32_t code = rec.base + res + (head.mode ? bilinear(a00, a10, a01, a11, u, v, g.p) : head.base);
                out[size_t(y - r.y0) * r.w + (x - r.x0)] =
                    info.quantized ? uint32_t(std::min<uint64_t>(uint64_t(code) * step, top)) : code;
            }
        }
    }
}

}  // namespace qs::detail
