// The block heightfield codec (paper §5.4 after Andujar; format-spec/codec-block.md):
// encoder, validator and block-wise decoder. The random-access sampler is inline in
// qs/detail/block_codec.h.
//
// Encoder choices, per heightfield: the codes are made relative to their minimum
// (Base_Bits = bits of the range); per block the minimum predictor and, where the range
// allows 32-bit arithmetic, the bilinear predictor are evaluated and the narrower
// residual width wins; the anchor grid is kept only when the bilinear blocks save more
// bits than the grid and the mode bits cost; the group size (1..16 blocks) is the one
// that gives the smallest payload.
#include <algorithm>
#include <bit>
#include <optional>
#include <string>

#include "block_grid.h"

namespace qs::detail {

namespace {

using layout::Rect;

using namespace blockgrid;

// Header word 4 is Strides: Group_Stride | Descriptor_Bits << 16.
constexpr CodecSpec<BlockInfo> kSpec{
    "block heightfield", kBlockMaxPrefixBits, kBlockMaxGroupLog2, "Strides word",
    [](const BlockInfo& i) -> uint64_t { return i.groupWords() | i.descriptorBits() << 16; }, "residual offset"};

Status corrupt(const std::string& what) { return kSpec.corrupt(what); }

struct BlockChoice {
    uint32_t width = 0;
    uint32_t mode = 0;  // 0: minimum, 1: bilinear
    uint32_t base = 0;  // mode 0: block minimum; mode 1: offset added to the residuals
};

// Per-block prediction of both kinds; returns the chosen parameters per block.
struct Analysis {
    std::vector<BlockChoice> minimum, bilinear;  // bilinear empty when not allowed
    std::vector<uint32_t> anchors;               // (bw + 1) × (bh + 1), relative codes
};

Analysis analyse(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits) {
    Analysis a;
    const uint64_t blocks = uint64_t(g.bw) * g.bh;
    a.minimum.resize(blocks);
    const bool allowBilinear = allowsBilinear(baseBits, g.p);
    if (allowBilinear) {
        a.bilinear.resize(blocks);
        a.anchors = anchorGrid(codes, g, codeBase);
    }
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t bx = 0; bx < g.bw; ++bx) {
            const uint32_t pw = g.pw(bx), ph = g.ph(by);
            uint32_t lo = UINT32_MAX, hi = 0;
            int64_t rlo = INT64_MAX, rhi = INT64_MIN;
            const Anchors an = allowBilinear ? blockAnchors(a.anchors, g, bx, by) : Anchors{};
            for (uint32_t v = 0; v < ph; ++v) {
                const uint32_t* row = codes.data() + size_t(by * g.B + v) * g.w + size_t(bx) * g.B;
                for (uint32_t u = 0; u < pw; ++u) {
                    const uint32_t c = row[u] - codeBase;
                    lo = std::min(lo, c);
                    hi = std::max(hi, c);
                    if (allowBilinear) {
                        const int64_t r = int64_t(c) - int64_t(predict(an, u, v, g.p));
                        rlo = std::min(rlo, r);
                        rhi = std::max(rhi, r);
                    }
                }
            }
            const size_t k = size_t(by) * g.bw + bx;
            a.minimum[k] = {bitsFor(hi - lo), 0, lo};
            // The residual at the block origin is 0 (its anchor is that sample), so
            // rlo <= 0 and the offset -rlo fits Base_Bits.
            if (allowBilinear) a.bilinear[k] = {bitsFor(uint64_t(rhi - rlo)), 1, uint32_t(-rlo)};
        }
    return a;
}

struct Plan {
    BlockInfo info;
    std::vector<BlockChoice> blocks;
    std::vector<uint32_t> anchors;  // when info.hasAnchors
    uint64_t totalWords = 0;
};

// Samples whose residuals block bx of row by stores: B × ph for every block but the last
// of the row (its prefix counts whole blocks), pw × ph for that one.
uint64_t blockSamples(const Geometry& g, uint32_t bx, uint32_t by) {
    return (bx + 1 == g.bw ? uint64_t(g.pw(bx)) : uint64_t(g.B)) * g.ph(by);
}

// Payload words of a plan for group size 2^info.groupLog2 (sets info.prefixBits).
uint64_t planWords(const Geometry& g, const std::vector<BlockChoice>& blocks, BlockInfo& info) {
    uint32_t maxPrefix = 0;
    uint64_t residualWords = 0;
    forEachGroup(g, groups(g, info.groupLog2), [&](uint32_t by, uint32_t, uint32_t bx0, uint32_t bx1) {
        uint32_t prefix = 0;
        uint64_t bits = 0;
        for (uint32_t bx = bx0; bx < bx1; ++bx) {
            const BlockChoice& b = blocks[size_t(by) * g.bw + bx];
            maxPrefix = std::max(maxPrefix, prefix);
            bits += blockSamples(g, bx, by) * b.width;
            prefix += b.width;
        }
        residualWords += (bits + 31) / 32;
    });
    info.prefixBits = bitsFor(maxPrefix);
    return payloadWords(g, info, residualWords);
}

Plan makePlan(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits,
              bool quantized) {
    Analysis a = analyse(codes, g, codeBase, baseBits);
    Plan plan;
    plan.info.baseBits = baseBits;
    plan.info.quantized = quantized;
    // Anchors pay off when the bilinear blocks save more residual bits than the grid
    // and one mode bit per block cost.
    if (!a.bilinear.empty()) {
        uint64_t saved = 0;
        for (uint32_t by = 0; by < g.bh; ++by)
            for (uint32_t bx = 0; bx < g.bw; ++bx) {
                const size_t k = size_t(by) * g.bw + bx;
                if (a.bilinear[k].width < a.minimum[k].width)
                    saved += uint64_t(g.pw(bx)) * g.ph(by) * (a.minimum[k].width - a.bilinear[k].width);
            }
        plan.info.hasAnchors = saved > g.anchors() * baseBits + uint64_t(g.bw) * g.bh + 31;
    }
    plan.blocks = a.minimum;
    uint32_t maxWidth = 0;
    for (size_t k = 0; k < plan.blocks.size(); ++k) {
        if (plan.info.hasAnchors && a.bilinear[k].width < a.minimum[k].width) plan.blocks[k] = a.bilinear[k];
        maxWidth = std::max(maxWidth, plan.blocks[k].width);
    }
    if (plan.info.hasAnchors) plan.anchors = std::move(a.anchors);
    plan.info.widthBits = bitsFor(maxWidth);
    plan.totalWords = chooseGroupSize(g, kBlockMaxGroupLog2, plan.blocks, plan.info, planWords);
    return plan;
}

}  // namespace

uint64_t blockEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block) {
    // The encoder keeps the smallest group size, so a bound of the layout with one block
    // per group bounds every choice: per block an offset word and a descriptor of at
    // most 6 + 1 + 32 bits (2 words), residuals of at most 32 bits with a padding word,
    // anchors at the widest that bilinear mode allows.
    const uint64_t blocks = uint64_t(blockCount(w, log2Block)) * blockCount(h, log2Block);
    return payloadBound(w, h, log2Block, 3, uint64_t(w) * h + blocks);
}

namespace {

// The plan of a payload with blocks of 2^log2Block, within the codec's 2^32-word addressing.
Expected<Plan> checkedPlan(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block,
                           uint32_t codeBase, uint32_t step) {
    QS_ASSIGN_OR_RETURN(Plan plan, planPayload(codes, w, h, log2Block, codeBase, step, makePlan));
    if (plan.totalWords >= (uint64_t(1) << 32))
        return Status(ErrorCode::kLimitExceeded, "block heightfield payload of " + std::to_string(plan.totalWords) +
                                                     " words exceeds the 2^32-word addressing of the codec");
    return plan;
}

// Appends the payload of a plan.
void writePlan(const Plan& plan, std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block,
               uint32_t codeBase, uint32_t step, uint32_t top, std::vector<uint8_t>& out) {
    const Geometry g = geometry(w, h, log2Block);
    const BlockInfo& info = plan.info;
    const Groups gr = groups(g, info.groupLog2);
    const uint32_t D = info.descriptorBits();

    std::vector<uint32_t> words;
    words.reserve(size_t(plan.totalWords));
    putHeader(words, info, h, gr, info.groupWords() | D << 16, step, top);
    // Group records: the residual offsets are filled in once the residuals are laid out.
    uint32_t prefix = 0;
    const std::vector<size_t> recordAt =
        putGroupRecords(words, g, gr, [&](BitWriter& bw, uint32_t slot, uint32_t bx, uint32_t by) {
        if (slot == 0) prefix = 0;
        if (bx >= g.bw) {
            bw.put(0, std::min(D, 32u));
            if (D > 32) bw.put(0, D - 32);
            return;
        }
        const BlockChoice& b = plan.blocks[size_t(by) * g.bw + bx];
        bw.put(b.width, info.widthBits);
        bw.put(b.mode, info.hasAnchors);
        bw.put(b.base, info.baseBits);
        bw.put(prefix, info.prefixBits);
        prefix += b.width;
    });
    if (info.hasAnchors) {
        BitWriter bw(words);
        for (uint32_t a : plan.anchors) bw.put(a, info.baseBits);
        bw.alignWord();
    }
    // Residuals, group by group, each block in Morton order of its cells.
    putGroupData(words, recordAt, g, gr, [&](BitWriter& bw, uint32_t bx, uint32_t by) {
        const BlockChoice& b = plan.blocks[size_t(by) * g.bw + bx];
        if (!b.width) return;
        const Anchors an = b.mode ? blockAnchors(plan.anchors, g, bx, by) : Anchors{};
        forEachCell(g, g.pw(bx), g.ph(by), [&](uint32_t u, uint32_t v) {
            const uint32_t c = codes[size_t(by * g.B + v) * g.w + size_t(bx) * g.B + u] - codeBase;
            bw.put(b.mode ? c - predict(an, u, v, g.p) + b.base : c - b.base, b.width);
        });
    });
    appendPayload(words, out);
}

}  // namespace

Status blockEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                   uint32_t step, uint32_t top, std::vector<uint8_t>& out) {
    QS_ASSIGN_OR_RETURN(const Plan plan, checkedPlan(codes, w, h, log2Block, codeBase, step));
    writePlan(plan, codes, w, h, log2Block, codeBase, step, top, out);
    return Status::ok();
}

Status blockEncodeSmallest(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t blockSize,
                           uint32_t codeBase, uint32_t step, uint32_t top, std::vector<uint8_t>& out,
                           uint32_t& log2Block) {
    std::optional<Plan> best;
    Status lastError;
    for (uint32_t p = kBlockMinLog2; p <= kBlockMaxLog2; ++p) {
        if (blockSize && (1u << p) != blockSize) continue;
        Expected<Plan> plan = checkedPlan(codes, w, h, p, codeBase, step);
        if (!plan) {
            lastError = plan.status();
            continue;
        }
        if (!best || plan->totalWords < best->totalWords) best = std::move(*plan), log2Block = p;
    }
    if (!best) return lastError;
    writePlan(*best, codes, w, h, log2Block, codeBase, step, top, out);
    return Status::ok();
}

Status blockValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                     uint32_t h, HeightfieldPayloadStats* stats) {
    return validatePayload(kSpec, rec, payload, size, w, h, stats,
                           [&](const Layout<BlockInfo>& l, uint32_t by, uint32_t gx, uint64_t index, uint64_t recWord,
                               uint64_t& cursor, HeightfieldPayloadStats& st) -> Status {
        const uint32_t G = l.gr.G, D = l.info.descriptorBits();
        uint32_t prefix = 0;
        uint64_t bits = 0;
        for (uint32_t slot = 0; slot < G; ++slot) {
            const uint32_t bx = gx * G + slot;
            const uint64_t desc = readBits(payload, (recWord + 1) * 32 + uint64_t(slot) * D, D);
            if (bx >= l.g.bw) {
                if (desc) return corrupt("unused descriptor slot " + std::to_string(slot) + " of a group is not zero");
                continue;
            }
            const BlockDescriptor dd = unpackDescriptor(desc, l.info);
            const std::string where = "block (" + std::to_string(bx) + ", " + std::to_string(by) + ")";
            if (dd.width > 32) return corrupt(where + " has bit width " + std::to_string(dd.width));
            if (dd.prefix != prefix)
                return corrupt(where + " prefix is " + std::to_string(dd.prefix) + ", expected " + std::to_string(prefix));
            prefix += dd.width;
            bits += blockSamples(l.g, bx, by) * dd.width;
            ++st.blocks;
            st.blocksBilinear += dd.mode;
            st.blocksFlat += dd.width == 0;
        }
        if (!zeroTail(payload, (recWord + 1) * 32 + uint64_t(G) * D, recWord + l.groupWords))
            return corrupt("padding of a group record is not zero");
        const uint64_t end = cursor + (bits + 31) / 32;
        if (end > l.nWords - kGuardWords)
            return corrupt("residuals of group " + std::to_string(index) + " end at word " + std::to_string(end) +
                           ", past the payload");
        if (!zeroTail(payload, cursor * 32 + bits, end)) return corrupt("padding after a group's residuals is not zero");
        cursor = end;
        return Status::ok();
    });
}

void blockDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                     const Rect& r, uint32_t* out) {
    namespace H = block_header;
    const BlockInfo info = BlockInfo::unpack(headerWord(payload, H::Layout_Info));
    const Geometry g = geometry(w, h, rec.param);
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t D = info.descriptorBits();
    const uint64_t anchorBit = uint64_t(headerWord(payload, H::Anchor_Offset)) * 32;
    const RectOut dst = rectOut(payload, info.quantized, r, out);
    forBlocksOf(g, info, r, [&](uint32_t bx, uint32_t by, uint32_t pw, uint32_t ph, uint64_t recWord) {
        const BlockDescriptor d =
            unpackDescriptor(readBits(payload, (recWord + 1) * 32 + uint64_t(bx & (G - 1)) * D, D), info);
        uint64_t bit = uint64_t(loadLe32(payload + 4 * recWord)) * 32 + uint64_t(g.B) * ph * d.prefix;
        const Anchors an = d.mode ? readAnchors(payload, anchorBit, info.baseBits, g, bx, by) : Anchors{};
        forEachCell(g, pw, ph, [&](uint32_t u, uint32_t v) {
            const uint32_t res = uint32_t(readBits(payload, bit, d.width));
            bit += d.width;
            dst.put(bx * g.B + u, by * g.B + v,
                    d.mode ? rec.base + predict(an, u, v, g.p) + res - d.base : rec.base + d.base + res);
        });
    });
}

}  // namespace qs::detail
