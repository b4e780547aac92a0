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

#include "block_grid.h"

namespace qs::detail {

namespace {

using layout::Rect;

using namespace blockgrid;

constexpr CodecSpec<RiceInfo> kSpec{"rice heightfield", kRiceMaxPrefixBits, kRiceMaxGroupLog2, "Group_Stride",
                                    [](const RiceInfo& i) -> uint64_t { return i.groupWords(); }, "data offset"};

Status corrupt(const std::string& what) { return kSpec.corrupt(what); }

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

// The residuals of block (bx, by) in Morton order: mode 0 against `base`, mode 1 against
// the bilinear prediction from anchors `a`, zigzag-mapped.
void residuals(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t bx, uint32_t by,
               uint32_t mode, uint32_t base, const Anchors& a, std::vector<uint32_t>& z) {
    z.clear();
    forEachCell(g, g.pw(bx), g.ph(by), [&](uint32_t u, uint32_t v) {
        const uint32_t c = codes[size_t(by * g.B + v) * g.w + size_t(bx) * g.B + u] - codeBase;
        z.push_back(mode ? zigzag(c - predict(a, u, v, g.p)) : c - base);
    });
}

struct Plan {
    RiceInfo info;
    std::vector<Choice> blocks;
    std::vector<uint32_t> anchors;
    uint64_t totalWords = UINT64_MAX;
};

// Payload words for group size 2^info.groupLog2 (sets info.prefixBits).
uint64_t planWords(const Geometry& g, const std::vector<Choice>& blocks, RiceInfo& info) {
    uint64_t maxPrefix = 0, dataWords = 0;
    forEachGroup(g, groups(g, info.groupLog2), [&](uint32_t by, uint32_t, uint32_t bx0, uint32_t bx1) {
        uint64_t bits = 0;
        for (uint32_t bx = bx0; bx < bx1; ++bx) {
            maxPrefix = std::max(maxPrefix, bits);
            bits += blocks[size_t(by) * g.bw + bx].bits;
        }
        dataWords += (bits + 31) / 32;
    });
    info.prefixBits = bitsFor(maxPrefix);
    if (info.prefixBits > kRiceMaxPrefixBits) return UINT64_MAX;
    return payloadWords(g, info, dataWords);
}

Plan makePlan(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits,
              bool quantized) {
    Plan plan;
    plan.info.baseBits = baseBits;
    plan.info.quantized = quantized;
    const uint64_t nBlocks = uint64_t(g.bw) * g.bh;
    const bool allowBilinear = allowsBilinear(baseBits, g.p);
    std::vector<Choice> minimum(nBlocks), bilin;
    std::vector<uint32_t> anchors;
    if (allowBilinear) {
        bilin.resize(nBlocks);
        anchors = anchorGrid(codes, g, codeBase);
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
            residuals(codes, g, codeBase, bx, by, 0, lo, Anchors{}, z);
            auto [k0, b0] = bestK(z);
            minimum[k] = {0, k0, lo, kRiceKBits + baseBits + b0};
            if (allowBilinear) {
                residuals(codes, g, codeBase, bx, by, 1, 0, blockAnchors(anchors, g, bx, by), z);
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
    plan.totalWords = chooseGroupSize(g, kRiceMaxGroupLog2, plan.blocks, plan.info, planWords);
    return plan;
}

}  // namespace

uint64_t riceEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block) {
    // A block never costs more than its fixed-width coding (k = bits of its largest
    // residual, every quotient 0): head (1 + 6 + 32 bits) and 33 bits per residual. With
    // one block per group: a data-offset word, a prefix word and a padding word per block.
    const uint64_t blocks = uint64_t(blockCount(w, log2Block)) * blockCount(h, log2Block);
    return payloadBound(w, h, log2Block, 2, (uint64_t(w) * h * 33 + 31) / 32 + 3 * blocks);
}

Status riceEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                  uint32_t step, uint32_t top, std::vector<uint8_t>& out) {
    QS_ASSIGN_OR_RETURN(const Plan plan, planPayload(codes, w, h, log2Block, codeBase, step, makePlan));
    if (plan.totalWords >= (uint64_t(1) << 32))
        return {ErrorCode::kLimitExceeded, "rice heightfield payload exceeds the 2^32-word addressing of the codec"};
    const Geometry g = geometry(w, h, log2Block);
    const RiceInfo& info = plan.info;
    const Groups gr = groups(g, info.groupLog2);

    std::vector<uint32_t> words;
    words.reserve(size_t(plan.totalWords));
    putHeader(words, info, h, gr, info.groupWords(), step, top);
    // Group records: data offsets and prefixes follow from the block sizes.
    uint64_t prefix = 0;
    const std::vector<size_t> recordAt =
        putGroupRecords(words, g, gr, [&](BitWriter& bw, uint32_t slot, uint32_t bx, uint32_t by) {
            if (slot == 0) prefix = 0;
            bw.put(bx < g.bw ? prefix : 0, info.prefixBits);
            if (bx < g.bw) prefix += plan.blocks[size_t(by) * g.bw + bx].bits;
        });
    if (info.hasAnchors) {
        BitWriter bw(words);
        for (uint32_t a : plan.anchors) bw.put(a, info.baseBits);
        bw.alignWord();
    }
    std::vector<uint32_t> z;
    putGroupData(words, recordAt, g, gr, [&](BitWriter& bw, uint32_t bx, uint32_t by) {
        const Choice& b = plan.blocks[size_t(by) * g.bw + bx];
        bw.put(b.mode, info.hasAnchors);
        bw.put(b.k, kRiceKBits);
        if (!b.mode) bw.put(b.base, info.baseBits);
        if (b.k == kRiceZeroBlock) return;
        residuals(codes, g, codeBase, bx, by, b.mode, b.base,
                  b.mode ? blockAnchors(plan.anchors, g, bx, by) : Anchors{}, z);
        for (uint32_t v : z) bw.put(v, b.k);
        for (uint32_t v : z) {
            bw.zeros(uint64_t(v) >> b.k);
            bw.put(1, 1);
        }
    });
    appendPayload(words, out);
    return Status::ok();
}

Status riceValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                    uint32_t h, HeightfieldPayloadStats* stats) {
    uint64_t headBits = 0;
    QS_RETURN_IF_ERROR(validatePayload(kSpec, rec, payload, size, w, h, stats,
                                       [&](const Layout<RiceInfo>& l, uint32_t by, uint32_t gx, uint64_t index,
                                           uint64_t recWord, uint64_t& cursor, HeightfieldPayloadStats& st) -> Status {
        const uint32_t G = l.gr.G;
        const uint64_t limitBit = (l.nWords - kGuardWords) * 32;  // block data ends at or before it
        const uint64_t groupBit = cursor * 32;
        uint64_t bit = groupBit;
        for (uint32_t slot = 0; slot < G; ++slot) {
            const uint32_t bx = gx * G + slot;
            const uint64_t prefix =
                readBits(payload, (recWord + 1) * 32 + uint64_t(slot) * l.info.prefixBits, l.info.prefixBits);
            if (bx >= l.g.bw) {
                if (prefix) return corrupt("unused prefix slot " + std::to_string(slot) + " of a group is not zero");
                continue;
            }
            const std::string where = "block (" + std::to_string(bx) + ", " + std::to_string(by) + ")";
            if (groupBit + prefix != bit)
                return corrupt(where + " prefix is " + std::to_string(prefix) + ", expected " +
                               std::to_string(bit - groupBit));
            // The head is read with one 8-byte load at bit / 8, inside the guard.
            if (bit + l.info.hasAnchors + kRiceKBits > limitBit)
                return corrupt(where + " starts past the end of the payload");
            const RiceBlockHead head = riceBlockHead(payload, bit, l.info);
            if (bit + head.bits > limitBit) return corrupt(where + " head ends past the end of the payload");
            if (head.k > kRiceZeroBlock) return corrupt(where + " has K " + std::to_string(head.k) + " (at most 33)");
            bit += head.bits;
            headBits += head.bits;
            ++st.blocks;
            st.blocksBilinear += head.mode;
            if (head.k == kRiceZeroBlock) {
                ++st.blocksFlat;
                continue;
            }
            const uint64_t n = uint64_t(l.g.pw(bx)) * l.g.ph(by);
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
        if (!zeroTail(payload, bit, end))
            return corrupt("padding after the data of group " + std::to_string(index) + " is not zero");
        cursor = end;
        return Status::ok();
    }));
    if (stats) {
        stats->headerBytes += headBits / 8;  // the block heads
        stats->residualBytes -= headBits / 8;
    }
    return Status::ok();
}

void riceDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                    const Rect& r, uint32_t* out) {
    namespace H = rice_header;
    const RiceInfo info = RiceInfo::unpack(loadLe32(payload + 4 * H::Layout_Info));
    const Geometry g = geometry(w, h, rec.param);
    const uint32_t G = 1u << info.groupLog2;
    const uint64_t anchorBit = uint64_t(loadLe32(payload + 4 * H::Anchor_Offset)) * 32;
    const RectOut dst = rectOut(payload, info.quantized, r, out);
    forBlocksOf(g, info, r, [&](uint32_t bx, uint32_t by, uint32_t pw, uint32_t ph, uint64_t recWord) {
        const uint64_t prefix =
            readBits(payload, (recWord + 1) * 32 + uint64_t(bx & (G - 1)) * info.prefixBits, info.prefixBits);
        const uint64_t start = uint64_t(loadLe32(payload + 4 * recWord)) * 32 + prefix;
        const RiceBlockHead head = riceBlockHead(payload, start, info);
        const Anchors an = head.mode ? readAnchors(payload, anchorBit, info.baseBits, g, bx, by) : Anchors{};
        const uint64_t lowAt = start + head.bits;
        const uint32_t k = head.k == kRiceZeroBlock ? 0 : head.k;
        uint64_t unary = lowAt + uint64_t(pw) * ph * k;
        uint32_t rank = 0;
        forEachCell(g, pw, ph, [&](uint32_t u, uint32_t v) {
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
                const uint32_t z = uint32_t((uint64_t(q) << k) | readBits(payload, lowAt + uint64_t(rank) * k, k));
                res = head.mode ? unzigzag(z) : z;
            }
            ++rank;
            dst.put(bx * g.B + u, by * g.B + v, rec.base + res + (head.mode ? predict(an, u, v, g.p) : head.base));
        });
    });
}

}  // namespace qs::detail
