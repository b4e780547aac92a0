// What the block heightfield codec (codec 4, block_codec.cpp) and the Rice codec (codec 5,
// rice_codec.cpp) share out of line. The two differ only in how a block's residuals are
// stored (codec-rice.md: "the grid, the codes, the blocks, the anchors and the Morton order
// of the cells are those of the block codec"), so the grid of blocks, the anchor grid, the
// groups of blocks and their records, the header words they have in common, the encoders'
// bit writer and the validators' checks of all these are written once, here.
//
// Both Info types (BlockInfo, RiceInfo) carry baseBits, prefixBits, groupLog2, hasAnchors
// and quantized and give headerWords() and groupWords(); the templates below take either.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "qs/codec.h"
#include "qs/detail/block_codec.h"

namespace qs::detail::blockgrid {

// The header words that both codecs have are named as in block_header (rice_codec.h
// asserts that rice_header agrees); word 4 is Strides in codec 4, Group_Stride in codec 5.
namespace H = block_header;

inline constexpr uint32_t kHeaderWords = kBlockHeaderWords;  // codec 5's too (kRiceHeaderWords)
inline constexpr uint32_t kGuardBytes = kBlockGuardBytes;    // codec 5's too (kRiceGuardBytes)
inline constexpr uint32_t kGuardWords = kGuardBytes / 4;

inline uint32_t bitsFor(uint64_t v) { return v ? uint32_t(64 - std::countl_zero(v)) : 0u; }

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

// The blocks of a w × h heightfield with blocks of 2^p.
struct Geometry {
    uint32_t p, B, w, h, bw, bh;
    uint32_t pw(uint32_t bx) const { return std::min(B, w - bx * B); }
    uint32_t ph(uint32_t by) const { return std::min(B, h - by * B); }
    uint64_t anchors() const { return uint64_t(bw + 1) * (bh + 1); }
};

inline Geometry geometry(uint32_t w, uint32_t h, uint32_t p) {
    return {p, 1u << p, w, h, blockCount(w, p), blockCount(h, p)};
}

// Calls cell(u, v) for the cells of a pw × ph block in the Morton order of its 2^p square.
template <typename Cell>
void forEachCell(const Geometry& g, uint32_t pw, uint32_t ph, Cell&& cell) {
    for (uint32_t m = 0; m < g.B * g.B; ++m) {
        uint32_t u, v;
        demorton(m, u, v);
        if (u >= pw || v >= ph) continue;
        cell(u, v);
    }
}

// The four anchors of a block, a00, a10, a01, a11 (relative codes), and the bilinear
// prediction from them.
using Anchors = std::array<uint32_t, 4>;
inline uint32_t predict(const Anchors& a, uint32_t u, uint32_t v, uint32_t p) {
    return bilinear(a[0], a[1], a[2], a[3], u, v, p);
}

// The anchor grid of the encoders: (bw + 1) × (bh + 1) codes relative to codeBase, at the
// block corners (the last row and column where a corner is past the heightfield).
inline std::vector<uint32_t> anchorGrid(std::span<const uint32_t> codes, const Geometry& g, uint32_t codeBase) {
    std::vector<uint32_t> grid(g.anchors());
    for (uint32_t j = 0; j <= g.bh; ++j)
        for (uint32_t i = 0; i <= g.bw; ++i) {
            const uint32_t x = uint32_t(std::min<uint64_t>(uint64_t(i) * g.B, g.w - 1));
            const uint32_t y = uint32_t(std::min<uint64_t>(uint64_t(j) * g.B, g.h - 1));
            grid[size_t(j) * (g.bw + 1) + i] = codes[size_t(y) * g.w + x] - codeBase;
        }
    return grid;
}

inline Anchors blockAnchors(const std::vector<uint32_t>& grid, const Geometry& g, uint32_t bx, uint32_t by) {
    const size_t s = g.bw + 1;
    return {grid[by * s + bx], grid[by * s + bx + 1], grid[(by + 1) * s + bx], grid[(by + 1) * s + bx + 1]};
}

// The anchors of block (bx, by) read from a validated payload's anchor array at bit
// anchorBit, baseBits each.
inline Anchors readAnchors(const uint8_t* payload, uint64_t anchorBit, uint32_t baseBits, const Geometry& g,
                           uint32_t bx, uint32_t by) {
    auto at = [&](uint32_t i, uint32_t j) {
        return uint32_t(readBits(payload, anchorBit + (uint64_t(j) * (g.bw + 1) + i) * baseBits, baseBits));
    };
    return {at(bx, by), at(bx + 1, by), at(bx, by + 1), at(bx + 1, by + 1)};
}

// The groups of 2^groupLog2 blocks of each row of blocks.
struct Groups {
    uint32_t G, perRow;
    uint64_t count;
};
inline Groups groups(const Geometry& g, uint32_t groupLog2) {
    const uint32_t G = 1u << groupLog2;
    const uint32_t perRow = (g.bw + G - 1) >> groupLog2;
    return {G, perRow, uint64_t(g.bh) * perRow};
}

// Calls group(by, gx, bx0, bx1) for each group of each row of blocks, in the order of the
// records: its blocks are bx0 .. bx1 - 1 of row by. When group returns a Status, the first
// error ends the walk and is returned.
template <typename Group>
auto forEachGroup(const Geometry& g, const Groups& gr, Group&& group) {
    using R = decltype(group(0u, 0u, 0u, 0u));
    for (uint32_t by = 0; by < g.bh; ++by)
        for (uint32_t gx = 0; gx < gr.perRow; ++gx) {
            if constexpr (std::is_void_v<R>) {
                group(by, gx, gx * gr.G, std::min(g.bw, (gx + 1) * gr.G));
            } else {
                QS_RETURN_IF_ERROR(group(by, gx, gx * gr.G, std::min(g.bw, (gx + 1) * gr.G)));
            }
        }
    if constexpr (!std::is_void_v<R>) return Status::ok();
}

// Payload words of a layout: header, group records, anchors (when present), dataWords
// of block data and the guard.
template <typename Info>
uint64_t payloadWords(const Geometry& g, const Info& info, uint64_t dataWords) {
    const uint64_t anchorWords = info.hasAnchors ? (g.anchors() * info.baseBits + 31) / 32 : 0;
    return info.headerWords() + groups(g, info.groupLog2).count * info.groupWords() + anchorWords + dataWords +
           kGuardWords;
}

// A worst-case payload in bytes with blocks of 2^log2Block: the largest header, the group
// records with one block per group (recordWords per block), anchors at the widest that
// bilinear blocks allow, the data words and the guard.
inline uint64_t payloadBound(uint32_t w, uint32_t h, uint32_t log2Block, uint64_t recordWords, uint64_t dataWords) {
    const Geometry g = geometry(w, h, log2Block);
    const uint64_t blocks = uint64_t(g.bw) * g.bh;
    const uint64_t anchorWords = (g.anchors() * (31 - 2 * log2Block) + 31) / 32;
    return 4 * (kHeaderWords + kBlockQuantWords + recordWords * blocks + anchorWords + dataWords) + kGuardBytes;
}

// The bit range of the codes (relative to codeBase) that Base_Bits must hold.
inline uint32_t codeRangeBits(std::span<const uint32_t> codes, uint32_t codeBase) {
    uint32_t range = 0;
    for (uint32_t c : codes) range = std::max(range, c - codeBase);
    return bitsFor(range);
}

// The encoders' first steps: the block size, then makePlan(codes, grid, codeBase,
// Base_Bits, quantized) with Base_Bits for the codes' range; step > 1 marks the codes as
// quantisation indices.
template <typename MakePlan>
auto planPayload(std::span<const uint32_t> codes, uint32_t w, uint32_t h, uint32_t log2Block, uint32_t codeBase,
                 uint32_t step, MakePlan&& makePlan) -> Expected<decltype(makePlan(codes, Geometry{}, 0u, 0u, false))> {
    if (log2Block < kBlockMinLog2 || log2Block > kBlockMaxLog2)
        return Status(ErrorCode::kInvalidArgument, "block size must be 4, 8 or 16");
    return makePlan(codes, geometry(w, h, log2Block), codeBase, codeRangeBits(codes, codeBase), step > 1);
}

// Whether bilinear blocks are possible: anchors of baseBits with 32-bit arithmetic.
inline bool allowsBilinear(uint32_t baseBits, uint32_t p) { return baseBits > 0 && baseBits + 2 * p <= 31; }

// The encoders' group size: a power of two up to 2^maxGroupLog2, not beyond the first
// one that covers a row, that gives the fewest payload words (planWords(g, blocks, info)
// with info.groupLog2 set; it sets the prefix width). Sets info.groupLog2 and
// info.prefixBits and returns the payload words.
template <typename Info, typename Blocks>
uint64_t chooseGroupSize(const Geometry& g, uint32_t maxGroupLog2, const Blocks& blocks, Info& info,
                         uint64_t (*planWords)(const Geometry&, const Blocks&, Info&)) {
    uint64_t best = UINT64_MAX;
    const Info base = info;
    for (uint32_t gl = 0; gl <= maxGroupLog2; ++gl) {
        Info trial = base;
        trial.groupLog2 = gl;
        const uint64_t words = planWords(g, blocks, trial);
        if (words < best) {
            best = words;
            info.groupLog2 = gl;
            info.prefixBits = trial.prefixBits;
        }
        if ((1u << gl) >= g.bw) break;
    }
    return best;
}

// The header words 0..4 (word 4: Strides or Group_Stride) and, when quantized, Step
// and Top of a payload whose group records follow the header.
template <typename Info>
void putHeader(std::vector<uint32_t>& words, const Info& info, uint32_t h, const Groups& gr, uint32_t word4,
               uint32_t step, uint32_t top) {
    words.push_back(info.pack());
    words.push_back(h);
    words.push_back(uint32_t(info.headerWords() + gr.count * info.groupWords()));  // Anchor_Offset
    words.push_back(gr.perRow * info.groupWords());                                // Row_Stride
    words.push_back(word4);
    if (info.quantized) {
        words.push_back(step);
        words.push_back(top);
    }
}

// Writes the group records, row of blocks by row: a data-offset word (0, filled by
// putGroupData) then slot(bw, slot, bx, by) for each of the G slots (bx past the row for
// the unused ones), word-aligned. Returns the word index of each record.
template <typename Slot>
std::vector<size_t> putGroupRecords(std::vector<uint32_t>& words, const Geometry& g, const Groups& gr, Slot&& slot) {
    std::vector<size_t> recordAt(gr.count);
    forEachGroup(g, gr, [&](uint32_t by, uint32_t gx, uint32_t bx0, uint32_t) {
        recordAt[size_t(by) * gr.perRow + gx] = words.size();
        words.push_back(0);
        BitWriter bw(words);
        for (uint32_t s = 0; s < gr.G; ++s) slot(bw, s, bx0 + s, by);
        bw.alignWord();
    });
    return recordAt;
}

// Writes the data of each group, word-aligned, in the order of the records: block(bw, bx,
// by) for its blocks; sets the records' data offsets.
template <typename Block>
void putGroupData(std::vector<uint32_t>& words, const std::vector<size_t>& recordAt, const Geometry& g,
                  const Groups& gr, Block&& block) {
    forEachGroup(g, gr, [&](uint32_t by, uint32_t gx, uint32_t bx0, uint32_t bx1) {
        words[recordAt[size_t(by) * gr.perRow + gx]] = uint32_t(words.size());
        BitWriter bw(words);
        for (uint32_t bx = bx0; bx < bx1; ++bx) block(bw, bx, by);
        bw.alignWord();
    });
}

// Appends the guard and the words to out.
inline void appendPayload(std::vector<uint32_t>& words, std::vector<uint8_t>& out) {
    for (uint32_t i = 0; i < kGuardWords; ++i) words.push_back(0);
    const size_t at = out.size();
    out.resize(at + words.size() * 4);
    std::memcpy(out.data() + at, words.data(), words.size() * 4);
}

// Decoding a rectangle: whether (x, y) is in r, and its output slot.
struct RectOut {
    const layout::Rect& r;
    uint32_t* out;
    uint32_t step, top;
    bool quantized;
    void put(uint32_t x, uint32_t y, uint32_t code) const {
        if (x < r.x0 || x >= r.x0 + r.w || y < r.y0 || y >= r.y0 + r.h) return;
        out[size_t(y - r.y0) * r.w + (x - r.x0)] =
            quantized ? uint32_t(std::min<uint64_t>(uint64_t(code) * step, top)) : code;
    }
};

inline RectOut rectOut(const uint8_t* payload, uint32_t quantized, const layout::Rect& r, uint32_t* out) {
    return {r, out, quantized ? loadLe32(payload + 4 * H::Step) : 1,
            quantized ? loadLe32(payload + 4 * H::Top) : UINT32_MAX, quantized != 0};
}

// Calls block(bx, by, pw, ph, recWord) for the blocks that rectangle r touches (block size
// pw × ph, recWord: the word index of its group record).
template <typename Info, typename Block>
void forBlocksOf(const Geometry& g, const Info& info, const layout::Rect& r, Block&& block) {
    const Groups gr = groups(g, info.groupLog2);
    for (uint32_t by = r.y0 >> g.p; by <= (r.y0 + r.h - 1) >> g.p; ++by)
        for (uint32_t bx = r.x0 >> g.p; bx <= (r.x0 + r.w - 1) >> g.p; ++bx)
            block(bx, by, g.pw(bx), g.ph(by),
                  info.headerWords() + (uint64_t(by) * gr.perRow + (bx >> info.groupLog2)) * info.groupWords());
}

// What a validator needs to know of its codec: the message prefix ("block heightfield"),
// the largest Prefix_Bits and Group_Log2, the name of header word 4 and its expected
// value, and the name of a group record's data offset.
template <typename Info>
struct CodecSpec {
    const char* name;
    uint32_t maxPrefixBits, maxGroupLog2;
    const char* word4Name;
    uint64_t (*word4)(const Info&);
    const char* offsetName;
    Status corrupt(const std::string& what) const { return {ErrorCode::kCorrupt, name + (": " + what)}; }
};

// What the validators establish about a payload before its group records: Layout_Info,
// and where the records, the anchors and the data are.
template <typename Info>
struct Layout {
    Info info;
    Geometry g;
    Groups gr;
    uint64_t nWords, headerWords, groupWords, anchorOffset, anchorWords, dataStart;
};

// Reserved bits from bit `from` up to the word boundary `toWord` of a payload are zero.
inline bool zeroTail(const uint8_t* payload, uint64_t from, uint64_t toWord) {
    for (uint64_t b = from; b < toWord * 32;) {
        const uint32_t n = uint32_t(std::min<uint64_t>(32, toWord * 32 - b));
        if (readBits(payload, b, n)) return false;
        b += n;
    }
    return true;
}

// The checks that codec-block.md and codec-rice.md share, in their order, up to the start
// of the block data: record parameter, payload size, header, Layout_Info (Width_Bits when
// the Info has it), Height, quantisation words, group records, Row_Stride, word 4,
// Anchor_Offset, anchor grid and its padding.
template <typename Info>
Expected<Layout<Info>> checkLayout(const CodecSpec<Info>& spec, const layout::HeightfieldRecord& rec,
                                   const uint8_t* payload, uint64_t size, uint32_t w, uint32_t h) {
    auto corrupt = [&](const std::string& what) { return spec.corrupt(what); };
    const uint32_t maxPrefixBits = spec.maxPrefixBits, maxGroupLog2 = spec.maxGroupLog2;
    const uint32_t p = rec.param;
    if (p < kBlockMinLog2 || p > kBlockMaxLog2)
        return corrupt("record parameter (log2 of the block size) is " + std::to_string(p) + ", expected 2, 3 or 4");
    if (size % 4) return corrupt("payload size " + std::to_string(size) + " is not a multiple of 4");
    const uint64_t nWords = size / 4;
    if (nWords < kHeaderWords) return corrupt("payload of " + std::to_string(size) + " bytes has no header");
    const uint32_t word0 = loadLe32(payload + 4 * H::Layout_Info);
    if (word0 & Info::kReservedMask) return corrupt("reserved bits of Layout_Info are set");
    const Info info = Info::unpack(word0);
    if (info.baseBits > 32) return corrupt("Base_Bits is " + std::to_string(info.baseBits) + " (at most 32)");
    if constexpr (requires { info.widthBits; }) {
        if (info.widthBits > 6) return corrupt("Width_Bits is " + std::to_string(info.widthBits) + " (at most 6)");
    }
    if (info.prefixBits > maxPrefixBits)
        return corrupt("Prefix_Bits is " + std::to_string(info.prefixBits) + " (at most " +
                       std::to_string(maxPrefixBits) + ")");
    if (info.groupLog2 > maxGroupLog2)
        return corrupt("Group_Log2 is " + std::to_string(info.groupLog2) + " (at most " + std::to_string(maxGroupLog2) +
                       ")");
    if (info.hasAnchors && !allowsBilinear(info.baseBits, p))
        return corrupt("anchors with Base_Bits " + std::to_string(info.baseBits) + " and blocks of " +
                       std::to_string(1u << p) + " (needs 1 <= Base_Bits <= " + std::to_string(31 - 2 * p) + ")");
    const uint32_t height = loadLe32(payload + 4 * H::Height);
    if (height != h)
        return corrupt("Height is " + std::to_string(height) + ", the domain has " + std::to_string(h) + " rows");
    const uint32_t headerWords = info.headerWords();
    if (nWords < headerWords) return corrupt("payload of " + std::to_string(size) + " bytes has no quantisation words");
    if (info.quantized && loadLe32(payload + 4 * H::Step) == 0) return corrupt("quantisation Step is 0");

    const Geometry g = geometry(w, h, p);
    const Groups gr = groups(g, info.groupLog2);
    const uint64_t groupWords = info.groupWords();
    // Sizes are checked against the payload before any product that could overflow.
    if (gr.count > nWords || headerWords + gr.count * groupWords > nWords)
        return corrupt(std::to_string(gr.count) + " group records of " + std::to_string(groupWords) +
                       " words do not fit in " + std::to_string(size) + " bytes");
    const uint64_t anchorOffset = headerWords + gr.count * groupWords;
    auto expectWord = [&](uint32_t field, const char* name, uint64_t want) {
        const uint32_t got = loadLe32(payload + 4 * field);
        return got == want ? Status::ok()
                           : corrupt(std::string(name) + " is " + std::to_string(got) + ", expected " +
                                     std::to_string(want));
    };
    QS_RETURN_IF_ERROR(expectWord(H::Row_Stride, "Row_Stride", uint64_t(gr.perRow) * groupWords));
    QS_RETURN_IF_ERROR(expectWord(4, spec.word4Name, spec.word4(info)));
    QS_RETURN_IF_ERROR(expectWord(H::Anchor_Offset, "Anchor_Offset", anchorOffset));
    uint64_t anchorWords = 0;
    if (info.hasAnchors) {
        if (g.anchors() > nWords * 32) return corrupt("the anchor grid does not fit in the payload");
        anchorWords = (g.anchors() * info.baseBits + 31) / 32;
    }
    const uint64_t dataStart = anchorOffset + anchorWords;
    if (dataStart + kGuardWords > nWords) return corrupt("payload ends inside the anchor grid");
    if (info.hasAnchors && !zeroTail(payload, anchorOffset * 32 + g.anchors() * info.baseBits, dataStart))
        return corrupt("padding after the anchor grid is not zero");
    return Layout<Info>{info, g, gr, nWords, headerWords, groupWords, anchorOffset, anchorWords, dataStart};
}

// Calls group(by, gx, index, recWord) for each group record of a layout, in order, after
// checking that the record's data offset is `cursor`, the word where the data of the
// groups before it ended; group moves cursor past its data. The first error ends the walk
// and is returned.
template <typename Info, typename Group>
Status checkGroups(const CodecSpec<Info>& spec, const uint8_t* payload, const Layout<Info>& l, uint64_t& cursor,
                   Group&& group) {
    return forEachGroup(l.g, l.gr, [&](uint32_t by, uint32_t gx, uint32_t, uint32_t) -> Status {
        const uint64_t index = uint64_t(by) * l.gr.perRow + gx;
        const uint64_t recWord = l.headerWords + index * l.groupWords;
        const uint32_t offset = loadLe32(payload + 4 * recWord);
        if (offset != cursor)
            return spec.corrupt("group " + std::to_string(index) + " " + spec.offsetName + " is " +
                                std::to_string(offset) + ", expected " + std::to_string(cursor));
        return group(by, gx, index, recWord);
    });
}

// The end of a validation: the data ended at word `cursor`, the guard follows and ends the
// payload. Fills the sizes of the stats (the block counts are the codec's).
template <typename Info>
Status checkGuard(const CodecSpec<Info>& spec, const uint8_t* payload, uint64_t size, const Layout<Info>& l,
                  uint64_t cursor, HeightfieldPayloadStats& st) {
    if (cursor + kGuardWords != l.nWords)
        return spec.corrupt("payload is " + std::to_string(size) + " bytes, its layout needs " +
                            std::to_string((cursor + kGuardWords) * 4));
    if (loadLe32(payload + 4 * cursor) || loadLe32(payload + 4 * cursor + 4))
        return spec.corrupt("guard bytes are not zero");
    st.samples = uint64_t(l.g.w) * l.g.h;
    st.totalBytes = size;
    st.headerBytes = l.anchorOffset * 4;
    st.anchorBytes = l.anchorWords * 4;
    st.residualBytes = (cursor - l.dataStart) * 4;
    st.guardBytes = kGuardBytes;
    return Status::ok();
}

// A whole validation: checkLayout, then group(l, by, gx, index, recWord, cursor, st) for
// each group record (checkGroups; it checks the group's blocks and data, moves cursor
// past them and counts the blocks in st), then checkGuard. Fills *stats when given.
template <typename Info, typename Group>
Status validatePayload(const CodecSpec<Info>& spec, const layout::HeightfieldRecord& rec, const uint8_t* payload,
                       uint64_t size, uint32_t w, uint32_t h, HeightfieldPayloadStats* stats, Group&& group) {
    QS_ASSIGN_OR_RETURN(const Layout<Info> l, checkLayout(spec, rec, payload, size, w, h));
    HeightfieldPayloadStats st;
    uint64_t cursor = l.dataStart;
    QS_RETURN_IF_ERROR(checkGroups(spec, payload, l, cursor, [&](uint32_t by, uint32_t gx, uint64_t index,
                                                                 uint64_t recWord) {
        return group(l, by, gx, index, recWord, cursor, st);
    }));
    QS_RETURN_IF_ERROR(checkGuard(spec, payload, size, l, cursor, st));
    if (stats) *stats = st;
    return Status::ok();
}

}  // namespace qs::detail::blockgrid
