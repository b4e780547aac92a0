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
#include <string>

#include "qs/codec.h"

namespace qs::detail {

namespace {

using layout::Rect;

uint32_t bitsFor(uint64_t v) { return v ? uint32_t(64 - std::countl_zero(v)) : 0u; }

Status corrupt(const std::string& what) { return {ErrorCode::kCorrupt, "block heightfield: " + what}; }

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

Geometry geometry(uint32_t w, uint32_t h, uint32_t p) {
    return {p, 1u << p, w, h, blockCount(w, p), blockCount(h, p)};
}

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

uint32_t anchorAt(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t i, uint32_t j) {
    const uint32_t x = uint32_t(std::min<uint64_t>(uint64_t(i) * g.B, g.w - 1));
    const uint32_t y = uint32_t(std::min<uint64_t>(uint64_t(j) * g.B, g.h - 1));
    return codes[size_t(y) * g.w + x] - codeBase;
}

Analysis analyse(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits) {
    Analysis a;
    const uint64_t blocks = uint64_t(g.bw) * g.bh;
    a.minimum.resize(blocks);
    const bool allowBilinear = baseBits > 0 && baseBits + 2 * g.p <= 31;
    if (allowBilinear) {
        a.bilinear.resize(blocks);
        a.anchors.resize(g.anchors());
        for (uint32_t j = 0; j <= g.bh; ++j)
            for (uint32_t i = 0; i <= g.bw; ++i)
                a.anchors[size_t(j) * (g.bw + 1) + i] = anchorAt(codes, g, codeBase, i, j);
    }
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t bx = 0; bx < g.bw; ++bx) {
            const uint32_t pw = g.pw(bx), ph = g.ph(by);
            uint32_t lo = UINT32_MAX, hi = 0;
            int64_t rlo = INT64_MAX, rhi = INT64_MIN;
            uint32_t a00 = 0, a10 = 0, a01 = 0, a11 = 0;
            if (allowBilinear) {
                const size_t s = g.bw + 1;
                a00 = a.anchors[by * s + bx], a10 = a.anchors[by * s + bx + 1];
                a01 = a.anchors[(by + 1) * s + bx], a11 = a.anchors[(by + 1) * s + bx + 1];
            }
            for (uint32_t v = 0; v < ph; ++v) {
                const uint32_t* row = codes.data() + size_t(by * g.B + v) * g.w + size_t(bx) * g.B;
                for (uint32_t u = 0; u < pw; ++u) {
                    const uint32_t c = row[u] - codeBase;
                    lo = std::min(lo, c);
                    hi = std::max(hi, c);
                    if (allowBilinear) {
                        const int64_t r = int64_t(c) - int64_t(bilinear(a00, a10, a01, a11, u, v, g.p));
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
    uint64_t totalWords = 0;
};

// Group records and residual words of a plan for group size 2^groupLog2.
uint64_t planWords(const Geometry& g, const std::vector<BlockChoice>& blocks, BlockInfo& info) {
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    uint32_t maxPrefix = 0;
    uint64_t residualWords = 0;
    for (uint32_t by = 0; by < g.bh; ++by) {
        const uint64_t rowSamples = uint64_t(g.B) * g.ph(by);
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            uint32_t prefix = 0;
            uint64_t bits = 0;
            const uint32_t end = std::min(g.bw, (gx + 1) * G);
            for (uint32_t bx = gx * G; bx < end; ++bx) {
                const BlockChoice& b = blocks[size_t(by) * g.bw + bx];
                maxPrefix = std::max(maxPrefix, prefix);
                bits += (bx + 1 == g.bw ? uint64_t(g.pw(bx)) * g.ph(by) : rowSamples) * b.width;
                prefix += b.width;
            }
            residualWords += (bits + 31) / 32;
        }
    }
    info.prefixBits = bitsFor(maxPrefix);
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;
    const uint64_t anchorWords = info.hasAnchors ? (g.anchors() * info.baseBits + 31) / 32 : 0;
    return info.headerWords() + groups * info.groupWords() + anchorWords + residualWords + kBlockGuardBytes / 4;
}

Plan makePlan(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase, uint32_t baseBits,
              bool quantized) {
    const Analysis a = analyse(codes, g, codeBase, baseBits);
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
    plan.info.widthBits = bitsFor(maxWidth);
    plan.totalWords = UINT64_MAX;
    // Group size: a power of two up to 16 and not beyond the first one covering a row.
    for (uint32_t gl = 0; gl <= kBlockMaxGroupLog2; ++gl) {
        BlockInfo info = plan.info;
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

uint64_t blockEncodeBound(uint32_t w, uint32_t h, uint32_t log2Block) {
    // The encoder keeps the smallest group size, so a bound of the layout with one block
    // per group bounds every choice: per block an offset word and a descriptor of at
    // most 6 + 1 + 32 bits (2 words), residuals of at most 32 bits with a padding word,
    // anchors at the widest that bilinear mode allows.
    const Geometry g = geometry(w, h, log2Block);
    const uint64_t blocks = uint64_t(g.bw) * g.bh;
    const uint64_t anchorWords = (g.anchors() * (31 - 2 * log2Block) + 31) / 32;
    const uint64_t residualWords = uint64_t(w) * h + blocks;
    return 4 * (kBlockHeaderWords + kBlockQuantWords + 3 * blocks + anchorWords + residualWords) + kBlockGuardBytes;
}

Status blockEncode(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                   uint32_t step, uint32_t top, std::vector<uint8_t>& out) {
    if (log2Block < kBlockMinLog2 || log2Block > kBlockMaxLog2)
        return {ErrorCode::kInvalidArgument, "block size must be 4, 8 or 16"};
    const Geometry g = geometry(w, h, log2Block);
    uint32_t range = 0;
    for (uint32_t c : codes) range = std::max(range, c - codeBase);
    const bool quantized = step > 1;
    const Plan plan = makePlan(codes, g, codeBase, bitsFor(range), quantized);
    if (plan.totalWords >= (uint64_t(1) << 32))
        return {ErrorCode::kLimitExceeded, "block heightfield payload of " + std::to_string(plan.totalWords) +
                                               " words exceeds the 2^32-word addressing of the codec"};
    const BlockInfo& info = plan.info;
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t D = info.descriptorBits();
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;
    const uint32_t anchorOffset = uint32_t(info.headerWords() + groups * info.groupWords());

    std::vector<uint32_t> words;
    words.reserve(size_t(plan.totalWords));
    words.push_back(info.pack());
    words.push_back(h);
    words.push_back(anchorOffset);
    words.push_back(groupsPerRow * info.groupWords());
    words.push_back(info.groupWords() | D << 16);
    if (quantized) {
        words.push_back(step);
        words.push_back(top);
    }
    // Group records: the residual offsets are filled in once the residuals are laid out.
    std::vector<size_t> recordAt(groups);
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            recordAt[size_t(by) * groupsPerRow + gx] = words.size();
            words.push_back(0);
            BitWriter bw(words);
            uint32_t prefix = 0;
            for (uint32_t slot = 0; slot < G; ++slot) {
                const uint32_t bx = gx * G + slot;
                if (bx >= g.bw) {
                    bw.put(0, std::min(D, 32u));
                    if (D > 32) bw.put(0, D - 32);
                    continue;
                }
                const BlockChoice& b = plan.blocks[size_t(by) * g.bw + bx];
                bw.put(b.width, info.widthBits);
                bw.put(b.mode, info.hasAnchors);
                bw.put(b.base, info.baseBits);
                bw.put(prefix, info.prefixBits);
                prefix += b.width;
            }
            bw.alignWord();
        }
    std::vector<uint32_t> anchors;
    if (info.hasAnchors) {
        anchors.resize(g.anchors());
        for (uint32_t j = 0; j <= g.bh; ++j)
            for (uint32_t i = 0; i <= g.bw; ++i) anchors[size_t(j) * (g.bw + 1) + i] = anchorAt(codes, g, codeBase, i, j);
        BitWriter bw(words);
        for (uint32_t a : anchors) bw.put(a, info.baseBits);
        bw.alignWord();
    }
    // Residuals, group by group, each block in Morton order of its cells.
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            words[recordAt[size_t(by) * groupsPerRow + gx]] = uint32_t(words.size());
            BitWriter bw(words);
            for (uint32_t bx = gx * G; bx < std::min(g.bw, (gx + 1) * G); ++bx) {
                const BlockChoice& b = plan.blocks[size_t(by) * g.bw + bx];
                if (!b.width) continue;
                const uint32_t pw = g.pw(bx), ph = g.ph(by);
                uint32_t a00 = 0, a10 = 0, a01 = 0, a11 = 0;
                if (b.mode) {
                    const size_t s = g.bw + 1;
                    a00 = anchors[by * s + bx], a10 = anchors[by * s + bx + 1];
                    a01 = anchors[(by + 1) * s + bx], a11 = anchors[(by + 1) * s + bx + 1];
                }
                for (uint32_t m = 0; m < g.B * g.B; ++m) {
                    uint32_t u, v;
                    demorton(m, u, v);
                    if (u >= pw || v >= ph) continue;
                    const uint32_t c = codes[size_t(by * g.B + v) * g.w + size_t(bx) * g.B + u] - codeBase;
                    const uint32_t r = b.mode ? c - bilinear(a00, a10, a01, a11, u, v, g.p) + b.base : c - b.base;
                    bw.put(r, b.width);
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

Status blockValidate(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                     uint32_t h, HeightfieldPayloadStats* stats) {
    const uint32_t p = rec.param;
    if (p < kBlockMinLog2 || p > kBlockMaxLog2)
        return corrupt("record parameter (log2 of the block size) is " + std::to_string(p) + ", expected 2, 3 or 4");
    if (size % 4) return corrupt("payload size " + std::to_string(size) + " is not a multiple of 4");
    const uint64_t nWords = size / 4;
    if (nWords < kBlockHeaderWords) return corrupt("payload of " + std::to_string(size) + " bytes has no header");
    namespace H = block_header;
    const uint32_t word0 = headerWord(payload, H::Layout_Info);
    if (word0 & BlockInfo::kReservedMask) return corrupt("reserved bits of Layout_Info are set");
    const BlockInfo info = BlockInfo::unpack(word0);
    if (info.baseBits > 32) return corrupt("Base_Bits is " + std::to_string(info.baseBits) + " (at most 32)");
    if (info.widthBits > 6) return corrupt("Width_Bits is " + std::to_string(info.widthBits) + " (at most 6)");
    if (info.prefixBits > kBlockMaxPrefixBits)
        return corrupt("Prefix_Bits is " + std::to_string(info.prefixBits) + " (at most 9)");
    if (info.groupLog2 > kBlockMaxGroupLog2)
        return corrupt("Group_Log2 is " + std::to_string(info.groupLog2) + " (at most 4)");
    if (info.hasAnchors && (info.baseBits == 0 || info.baseBits + 2 * p > 31))
        return corrupt("anchors with Base_Bits " + std::to_string(info.baseBits) + " and blocks of " +
                       std::to_string(1u << p) + " (needs 1 <= Base_Bits <= " + std::to_string(31 - 2 * p) + ")");
    if (headerWord(payload, H::Height) != h)
        return corrupt("Height is " + std::to_string(headerWord(payload, H::Height)) + ", the domain has " +
                       std::to_string(h) + " rows");
    const uint32_t headerWords = info.headerWords();
    if (nWords < headerWords) return corrupt("payload of " + std::to_string(size) + " bytes has no quantisation words");
    if (info.quantized && headerWord(payload, H::Step) == 0) return corrupt("quantisation Step is 0");

    const Geometry g = geometry(w, h, p);
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t D = info.descriptorBits();
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t groups = uint64_t(g.bh) * groupsPerRow;
    const uint64_t groupWords = info.groupWords();
    // Sizes are checked against the payload before any product that could overflow.
    if (groups > nWords || headerWords + groups * groupWords > nWords)
        return corrupt(std::to_string(groups) + " group records of " + std::to_string(groupWords) +
                         " words do not fit in " + std::to_string(size) + " bytes");
    const uint64_t anchorOffset = headerWords + groups * groupWords;
    if (headerWord(payload, H::Row_Stride) != uint64_t(groupsPerRow) * groupWords)
        return corrupt("Row_Stride is " + std::to_string(headerWord(payload, H::Row_Stride)) + ", expected " +
                       std::to_string(uint64_t(groupsPerRow) * groupWords));
    if (headerWord(payload, H::Strides) != (groupWords | D << 16))
        return corrupt("Strides word is " + std::to_string(headerWord(payload, H::Strides)) + ", expected " +
                       std::to_string(groupWords | D << 16));
    if (headerWord(payload, H::Anchor_Offset) != anchorOffset)
        return corrupt("Anchor_Offset is " + std::to_string(headerWord(payload, H::Anchor_Offset)) + ", expected " +
                       std::to_string(anchorOffset));
    uint64_t anchorWords = 0;
    if (info.hasAnchors) {
        if (g.anchors() > nWords * 32) return corrupt("the anchor grid does not fit in the payload");
        anchorWords = (g.anchors() * info.baseBits + 31) / 32;
    }
    const uint64_t residualStart = anchorOffset + anchorWords;
    if (residualStart + kBlockGuardBytes / 4 > nWords) return corrupt("payload ends inside the anchor grid");
    const uint64_t residualLimit = nWords - kBlockGuardBytes / 4;

    // Reserved bits from bit `from` up to the word boundary `toWord` must be zero.
    auto zeroTail = [&](uint64_t from, uint64_t toWord) {
        for (uint64_t b = from; b < toWord * 32;) {
            const uint32_t n = uint32_t(std::min<uint64_t>(32, toWord * 32 - b));
            if (readBits(payload, b, n)) return false;
            b += n;
        }
        return true;
    };
    if (info.hasAnchors && !zeroTail(anchorOffset * 32 + g.anchors() * info.baseBits, residualStart))
        return corrupt("padding after the anchor grid is not zero");

    HeightfieldPayloadStats st;
    uint64_t cursor = residualStart;
    for (uint32_t by = 0; by < g.bh; ++by) {
        const uint64_t rowSamples = uint64_t(g.B) * g.ph(by);
        for (uint32_t gx = 0; gx < groupsPerRow; ++gx) {
            const uint64_t recWord = headerWords + (uint64_t(by) * groupsPerRow + gx) * groupWords;
            const uint32_t offset = loadLe32(payload + 4 * recWord);
            if (offset != cursor)
                return corrupt("group " + std::to_string(uint64_t(by) * groupsPerRow + gx) + " residual offset is " +
                               std::to_string(offset) + ", expected " + std::to_string(cursor));
            uint32_t prefix = 0;
            uint64_t bits = 0;
            for (uint32_t slot = 0; slot < G; ++slot) {
                const uint32_t bx = gx * G + slot;
                const uint64_t descBit = (recWord + 1) * 32 + uint64_t(slot) * D;
                const uint64_t desc = readBits(payload, descBit, D);
                if (bx >= g.bw) {
                    if (desc) return corrupt("unused descriptor slot " + std::to_string(slot) + " of a group is not zero");
                    continue;
                }
                const BlockDescriptor dd = unpackDescriptor(desc, info);
                const uint32_t width = dd.width, mode = dd.mode, got = dd.prefix;
                if (width > 32)
                    return corrupt("block (" + std::to_string(bx) + ", " + std::to_string(by) + ") has bit width " +
                                   std::to_string(width));
                if (got != prefix)
                    return corrupt("block (" + std::to_string(bx) + ", " + std::to_string(by) + ") prefix is " +
                                   std::to_string(got) + ", expected " + std::to_string(prefix));
                prefix += width;
                bits += (bx + 1 == g.bw ? uint64_t(g.pw(bx)) * g.ph(by) : rowSamples) * width;
                ++st.blocks;
                st.blocksBilinear += mode;
                st.blocksFlat += width == 0;
            }
            if (!zeroTail((recWord + 1) * 32 + uint64_t(G) * D, recWord + groupWords))
                return corrupt("padding of a group record is not zero");
            const uint64_t end = cursor + (bits + 31) / 32;
            if (end > residualLimit)
                return corrupt("residuals of group " + std::to_string(uint64_t(by) * groupsPerRow + gx) +
                                 " end at word " + std::to_string(end) + ", past the payload");
            if (!zeroTail(cursor * 32 + bits, end)) return corrupt("padding after a group's residuals is not zero");
            cursor = end;
        }
    }
    if (cursor + kBlockGuardBytes / 4 != nWords)
        return corrupt("payload is " + std::to_string(size) + " bytes, its layout needs " +
                       std::to_string((cursor + kBlockGuardBytes / 4) * 4));
    if (loadLe32(payload + 4 * cursor) || loadLe32(payload + 4 * cursor + 4)) return corrupt("guard bytes are not zero");
    if (stats) {
        st.samples = uint64_t(w) * h;
        st.totalBytes = size;
        st.headerBytes = anchorOffset * 4;
        st.anchorBytes = anchorWords * 4;
        st.residualBytes = (cursor - residualStart) * 4;
        st.guardBytes = kBlockGuardBytes;
        *stats = st;
    }
    return Status::ok();
}

void blockDecodeRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t h,
                     const Rect& r, uint32_t* out) {
    namespace H = block_header;
    const BlockInfo info = BlockInfo::unpack(headerWord(payload, H::Layout_Info));
    const Geometry g = geometry(w, h, rec.param);
    const uint32_t G = 1u << info.groupLog2;
    const uint32_t D = info.descriptorBits();
    const uint32_t groupsPerRow = (g.bw + G - 1) >> info.groupLog2;
    const uint64_t anchorBit = uint64_t(headerWord(payload, H::Anchor_Offset)) * 32;
    const uint32_t step = info.quantized ? headerWord(payload, H::Step) : 1;
    const uint32_t top = info.quantized ? headerWord(payload, H::Top) : UINT32_MAX;
    const uint32_t bb = info.baseBits;
    auto anchor = [&](uint32_t i, uint32_t j) {
        return uint32_t(readBits(payload, anchorBit + (uint64_t(j) * (g.bw + 1) + i) * bb, bb));
    };
    for (uint32_t by = r.y0 >> g.p; by <= (r.y0 + r.h - 1) >> g.p; ++by) {
        const uint32_t ph = g.ph(by);
        for (uint32_t bx = r.x0 >> g.p; bx <= (r.x0 + r.w - 1) >> g.p; ++bx) {
            const uint32_t pw = g.pw(bx);
            const uint64_t recWord =
                info.headerWords() + (uint64_t(by) * groupsPerRow + (bx >> info.groupLog2)) * info.groupWords();
            const BlockDescriptor d =
                unpackDescriptor(readBits(payload, (recWord + 1) * 32 + uint64_t(bx & (G - 1)) * D, D), info);
            const uint32_t width = d.width, mode = d.mode, base = d.base, prefix = d.prefix;
            uint64_t bit = uint64_t(loadLe32(payload + 4 * recWord)) * 32 + uint64_t(g.B) * ph * prefix;
            uint32_t a00 = 0, a10 = 0, a01 = 0, a11 = 0;
            if (mode) a00 = anchor(bx, by), a10 = anchor(bx + 1, by), a01 = anchor(bx, by + 1), a11 = anchor(bx + 1, by + 1);
            for (uint32_t m = 0; m < g.B * g.B; ++m) {
                uint32_t u, v;
                demorton(m, u, v);
                if (u >= pw || v >= ph) continue;
                const uint32_t res = uint32_t(readBits(payload, bit, width));
                bit += width;
                const uint32_t x = bx * g.B + u, y = by * g.B + v;
                if (x < r.x0 || x >= r.x0 + r.w || y < r.y0 || y >= r.y0 + r.h) continue;
                const uint32_t code =
                    mode ? rec.base + bilinear(a00, a10, a01, a11, u, v, g.p) + res - base : rec.base + base + res;
                out[size_t(y - r.y0) * r.w + (x - r.x0)] =
                    info.quantized ? uint32_t(std::min<uint64_t>(uint64_t(code) * step, top)) : code;
            }
        }
    }
}

}  // namespace qs::detail
