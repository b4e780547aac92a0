// qs_ref_decode: the reference decoder of the QuadStack file format, version 1.0.
//
// Written from format-spec/quadstack-format.md, codec-block.md, codec-rice.md,
// codec-brick.md and mipmaps.md alone: it
// includes nothing of libqs and uses only the C++ standard library, xxHash (for the
// checksums) and liblzma (for compressed sections, §15.5: LZMA2 is liblzma's format). It favours being obviously right over being fast: every heightfield is
// decoded whole (codec 4 sample by sample, as codec-block.md's "Decoding one sample"), then
// every column is decoded by the column algorithm of §9.2, checking the invariant of §10
// on the way; a MIPS section is checked for its layout at load and, after the columns, for
// its texels (every decoding is also a full validation).
//
//   qs_ref_decode FILE.qs OUT.raw   decodes to a dense raw volume: x fastest, then y,
//                                   then z; values little-endian, 1, 2 or 4 bytes
//   qs_ref_decode FILE.qs           validates only
//   qs_ref_decode FILE.qs --column X Y [--column X Y ...]
//                                   load checks, then only the named columns (for planes
//                                   too large to decode whole)
//   --var K (after FILE.qs)          in a file of several variables (§15.2), decode
//                                   variable K (default 0); every variable is checked
//
// Exit status 0 on success. A file the spec says to reject prints
// "error CODE NAME: message" (CODE from §12) on stderr and exits with status 1; a usage
// or I/O problem exits with status 2.
//
// Heightfield codecs are one function each (kCodecs): adding a codec is adding one
// function that checks and decodes a payload.
#include <lzma.h>
#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

// --- errors (§12) ---------------------------------------------------------------------

enum Code : int {
    kBadMagic = 3,
    kUnsupportedVersion = 4,
    kTruncated = 5,
    kChecksumMismatch = 6,
    kCorrupt = 7,
    kLimitExceeded = 8,
    kUnknownRequiredSection = 9,
    kInvariantViolation = 10,
    kTreeCycle = 11,
    kUnknownCodec = 12,
    kDimsOverflow = 16,
};

const char* codeName(int c) {
    switch (c) {
        case kBadMagic: return "bad-magic";
        case kUnsupportedVersion: return "unsupported-version";
        case kTruncated: return "truncated";
        case kChecksumMismatch: return "checksum-mismatch";
        case kCorrupt: return "corrupt";
        case kLimitExceeded: return "limit-exceeded";
        case kUnknownRequiredSection: return "unknown-required-section";
        case kInvariantViolation: return "invariant-violation";
        case kTreeCycle: return "tree-cycle";
        case kUnknownCodec: return "unknown-codec";
        case kDimsOverflow: return "dims-overflow";
    }
    return "?";
}

struct Reject {
    int code;
    std::string message;
};

[[noreturn]] void reject(int code, const std::string& message) { throw Reject{code, message}; }

std::string str(uint64_t v) { return std::to_string(v); }

// --- little-endian fields (§2) ----------------------------------------------------------

using Bytes = std::vector<uint8_t>;

uint64_t le(const uint8_t* p, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | p[i];
    return v;
}

// Sequential reader over one optional section (§6.6, §6.7): a fixed-size field past the
// end is "truncated", a length or count that cannot fit is "corrupt".
struct Cursor {
    const uint8_t* p;
    uint64_t size, pos = 0;
    const char* section;

    uint64_t left() const { return size - pos; }
    uint64_t get(int n, const char* field) {
        if (uint64_t(n) > left()) reject(kTruncated, std::string(section) + " field " + field + " runs past the end");
        const uint64_t v = le(p + pos, n);
        pos += uint64_t(n);
        return v;
    }
    std::string text(const char* field) {
        const uint64_t n = get(4, field);
        if (n > left()) reject(kCorrupt, std::string(section) + " field " + field + " is longer than the section");
        std::string s(reinterpret_cast<const char*>(p + pos), size_t(n));
        pos += n;
        return s;
    }
};

// --- constants of §4 and §5 --------------------------------------------------------------

constexpr uint8_t kMagic[8] = {0x89, 'Q', 'S', 'T', 'K', 0x0D, 0x0A, 0x1A};
constexpr uint64_t kHeaderBytes = 64, kEntryBytes = 32, kMaxSections = 1024;
constexpr uint32_t kReservedFlags = 0xFFFF0000u;  // bits 16..31 of Header_Flags / Section_Flags
constexpr uint32_t kRequired = 1u;
constexpr uint32_t kWildcard = 0xFFFFFFFFu, kInline = 0x80000000u;

constexpr uint32_t id(const char (&s)[5]) {
    return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
           uint32_t(uint8_t(s[3])) << 24;
}
const std::set<uint32_t> kKnownSections = {id("TREE"), id("GSTK"), id("HDIR"), id("HDAT"), id("PALT"),
                                           id("MIPS"), id("ATTR"), id("GEOR"), id("META"), id("FEAT"),
                                           id("VARS"), id("BDIR"), id("BDAT")};
// The sections of one variable's tree (§15.2); the others are shared.
const std::set<uint32_t> kTreeSections = {id("TREE"), id("GSTK"), id("HDIR"), id("HDAT"), id("PALT"),
                                          id("MIPS"), id("ATTR"), id("BDIR"), id("BDAT")};
// FEAT Feature_Bits this decoder implements (§15.1): bit 0, Codec_5; bit 4, Brick_Intervals;
// bit 6, Variables; bit 8, Compressed_Sections; bit 9, Codec_6.
constexpr uint64_t kFeatureCodec5 = 1, kFeatureBricks = 1u << 4, kFeatureVariables = 1u << 6,
                   kFeatureCompressed = 1u << 8, kFeatureCodec6 = 1u << 9;
constexpr uint64_t kKnownFeatures =
    kFeatureCodec5 | kFeatureBricks | kFeatureVariables | kFeatureCompressed | kFeatureCodec6;
constexpr uint32_t kCompressedFlag = 1u << 1;  // Section_Flags bit 1 under Compressed_Sections (§15.5)
constexpr uint32_t kBrickAttr = 0x80000000u;

std::string idText(uint32_t v) {
    std::string s;
    for (int i = 0; i < 4; ++i) s += char(v >> (8 * i));
    return "'" + s + "'";
}

uint64_t align64(uint64_t v) { return (v + 63) / 64 * 64; }

// --- the decoded parts --------------------------------------------------------------------

struct Rect {
    uint32_t x0, y0, w, h;
};

// Children of a rectangle (§8.1): order (low x, low y), (high x, low y), (low x, high y),
// (high x, high y); an axis of length 1 is not split; the low half takes ceil(n / 2).
std::vector<Rect> children(const Rect& r) {
    std::vector<Rect> xs, out;
    // ceil(n / 2) computed in 64 bits: n + 1 wraps in 32 bits at n = 2^32 - 1.
    const uint32_t wl = uint32_t((uint64_t(r.w) + 1) / 2), hl = uint32_t((uint64_t(r.h) + 1) / 2);
    std::vector<std::pair<uint32_t, uint32_t>> xr = {{r.x0, r.w}}, yr = {{r.y0, r.h}};
    if (r.w > 1) xr = {{r.x0, wl}, {r.x0 + wl, r.w - wl}};
    if (r.h > 1) yr = {{r.y0, hl}, {r.y0 + hl, r.h - hl}};
    if (xr.size() * yr.size() == 1) return out;
    for (auto [y, h] : yr)
        for (auto [x, w] : xr) out.push_back({x, y, w, h});
    return out;
}

struct HfRecord {
    uint8_t codec, depth, param, flags;
    uint32_t base;
    uint64_t offset;
};

// A codec checks that `size` payload bytes are a valid w x h heightfield under `rec` and
// decodes it into out (w * h heights, row-major), or rejects the file.
using Codec = void (*)(const HfRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w, uint32_t h,
                       std::vector<uint32_t>& out);

void needSize(uint64_t size, uint64_t want, const char* codec) {
    if (size != want)
        reject(kCorrupt, std::string(codec) + " payload is " + str(size) + " bytes, needs " + str(want));
}
void needParamZero(const HfRecord& rec, const char* codec) {
    if (rec.param != 0) reject(kCorrupt, std::string(codec) + " heightfield with Param " + str(rec.param));
}

// Codec 1 (§7.2): every height is Base; no payload.
void decodeConstant(const HfRecord& rec, const uint8_t*, uint64_t size, uint32_t w, uint32_t h,
                    std::vector<uint32_t>& out) {
    needSize(size, 0, "constant");
    needParamZero(rec, "constant");
    out.assign(uint64_t(w) * h, rec.base);
}

// Codec 2 (§7.3): Base + u16 per column, padded with zeros to a multiple of 4 bytes.
void decodeRaw16(const HfRecord& rec, const uint8_t* p, uint64_t size, uint32_t w, uint32_t h,
                 std::vector<uint32_t>& out) {
    const uint64_t n = uint64_t(w) * h;
    needSize(size, (2 * n + 3) / 4 * 4, "raw16");
    needParamZero(rec, "raw16");
    out.resize(n);
    for (uint64_t i = 0; i < n; ++i) {
        const uint64_t v = uint64_t(rec.base) + le(p + 2 * i, 2);
        if (v > 0xFFFFFFFFu) reject(kCorrupt, "raw16 height " + str(v) + " exceeds 2^32 - 1");
        out[i] = uint32_t(v);
    }
    for (uint64_t i = 2 * n; i < size; ++i)
        if (p[i]) reject(kCorrupt, "raw16 padding is not zero");
}

// Codec 3 (§7.4): u32 per column; Base must be 0.
void decodeRaw32(const HfRecord& rec, const uint8_t* p, uint64_t size, uint32_t w, uint32_t h,
                 std::vector<uint32_t>& out) {
    const uint64_t n = uint64_t(w) * h;
    if (rec.base != 0) reject(kCorrupt, "raw32 heightfield with Base " + str(rec.base));
    needSize(size, 4 * n, "raw32");
    needParamZero(rec, "raw32");
    out.resize(n);
    for (uint64_t i = 0; i < n; ++i) out[i] = uint32_t(le(p + 4 * i, 4));
}

// Codec 4 (§7.5): the block codec of format-spec/codec-block.md, checked as its section
// "Validation" says (the step numbers below are its list's) and decoded sample by sample
// with "Decoding one sample".

// The field of n bits (n <= 64) at bit offset `bit` of the payload: bit k of the payload is
// bit k mod 32 of Word[k / 32], i.e. bit k mod 8 of byte k / 8 (words are little-endian).
uint64_t field(const uint8_t* p, uint64_t bit, uint32_t n) {
    uint64_t v = 0;
    for (uint32_t i = 0; i < n; ++i) v |= uint64_t(p[(bit + i) / 8] >> ((bit + i) % 8) & 1u) << i;
    return v;
}

uint64_t ceilDiv(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

// Rank(u, v) of the cell (u, v) in a PW x PH block of 2^log2 x 2^log2 cells.
uint64_t rank(uint32_t u, uint32_t v, uint32_t pw, uint32_t ph, uint32_t log2) {
    auto clamp = [](int64_t a, int64_t hi) { return uint64_t(std::clamp<int64_t>(a, 0, hi)); };
    uint64_t r = 0;
    int64_t ox = 0, oy = 0;
    for (int l = int(log2) - 1; l >= 0; --l) {
        const int64_t s = int64_t(1) << l, a = (u >> l) & 1, b = (v >> l) & 1;
        if (b) r += clamp(ph - oy, s) * clamp(pw - ox, 2 * s);
        if (a) r += clamp(pw - ox, s) * clamp(ph - oy - b * s, s);
        ox += a * s;
        oy += b * s;
    }
    return r;
}

uint64_t morton(uint32_t u, uint32_t v) {
    uint64_t m = 0;
    for (int k = 0; k < 16; ++k) m |= uint64_t(u >> k & 1) << (2 * k) | uint64_t(v >> k & 1) << (2 * k + 1);
    return m;
}

// What the block codec (codec 4) and the Rice codec (codec 5) check alike: step 1 of their
// validation (Block_Log2, the payload's size) on construction, and with header() the end
// of step 2 and step 3 (Base_Bits with anchors, the header's length, Height, Step).
struct BlockPayload {
    struct Header {
        uint64_t words, step, topHeight;
    };
    const uint8_t* p;
    uint64_t nWords;
    uint32_t log2;
    std::string what;  // "block payload: ", "rice payload: "

    BlockPayload(const uint8_t* payload, uint64_t size, uint32_t blockLog2, std::string context)
        : p(payload), nWords(size / 4), log2(blockLog2), what(std::move(context)) {
        if (log2 < 2 || log2 > 4) bad("Block_Log2 (Param) " + str(log2));
        if (size % 4) bad("size not a multiple of 4");
        if (nWords < 5) bad("shorter than the header");
    }
    [[noreturn]] void bad(const std::string& m) const { reject(kCorrupt, what + m); }
    uint32_t word(uint64_t i) const { return uint32_t(le(p + 4 * i, 4)); }
    Header header(uint32_t baseBits, uint32_t anchors, uint32_t quantized, uint32_t h) const {
        if (anchors && (baseBits < 1 || baseBits > 31 - 2 * log2)) bad("Base_Bits out of range for anchors");
        const uint64_t headerWords = 5 + 2 * quantized;
        if (nWords < headerWords) bad("shorter than the header");
        if (word(1) != h) bad("Height " + str(word(1)) + " for a domain of " + str(h) + " rows");
        const uint64_t step = quantized ? word(5) : 1, topHeight = quantized ? word(6) : 0;
        if (step == 0) bad("Step 0");
        return {headerWords, step, topHeight};
    }
    // Steps 4 and 5: the group directory (Row_Stride; word 4, the group stride with
    // strideTag, named strideName), Anchor_Offset, the anchors and the zero bits after
    // them, the start of the blocks' data (startName) two words before the end at most.
    struct Groups {
        uint64_t B, G, bxCount, byCount, groupStride, groupsPerRow, anchorOffset, anchorCount, dataStart;
    };
    Groups groups(uint32_t w, uint32_t h, uint32_t groupLog2, uint64_t blockBits, uint64_t headerWords,
                  uint32_t anchors, uint32_t baseBits, uint64_t strideTag, const char* strideName,
                  const char* startName) const {
        Groups g;
        g.B = uint64_t(1) << log2, g.bxCount = ceilDiv(w, g.B), g.byCount = ceilDiv(h, g.B);
        g.G = uint64_t(1) << groupLog2;
        g.groupStride = 1 + ceilDiv(g.G * blockBits, 32), g.groupsPerRow = ceilDiv(g.bxCount, g.G);
        const uint64_t groups = g.byCount * g.groupsPerRow;
        if (groups > nWords) bad("more groups than words");
        if (word(3) != g.groupsPerRow * g.groupStride) bad("Row_Stride");
        if (word(4) != (g.groupStride | strideTag)) bad(strideName);
        g.anchorOffset = headerWords + groups * g.groupStride;
        if (word(2) != g.anchorOffset) bad("Anchor_Offset");
        g.anchorCount = anchors ? (g.bxCount + 1) * (g.byCount + 1) : 0;
        if (g.anchorCount > 32 * nWords) bad("the anchors cannot fit");
        g.dataStart = g.anchorOffset + ceilDiv(g.anchorCount * baseBits, 32);
        if (g.dataStart + 2 > nWords) bad(std::string(startName) + " + 2 words past the payload");
        for (uint64_t b = g.anchorOffset * 32 + g.anchorCount * baseBits; b < g.dataStart * 32; ++b)
            if (field(p, b, 1)) bad("padding after the anchors");
        return g;
    }
};

void decodeBlock(const HfRecord& rec, const uint8_t* p, uint64_t size, uint32_t w, uint32_t h,
                 std::vector<uint32_t>& out) {
    const BlockPayload pl(p, size, rec.param, "block payload: ");
    auto bad = [](const std::string& m) { reject(kCorrupt, "block payload: " + m); };
    auto word = [&](uint64_t i) { return pl.word(i); };
    // 1. Block size, payload size (BlockPayload).
    const uint32_t log2 = rec.param;
    const uint64_t nWords = pl.nWords;
    // 2. Layout_Info.
    const uint32_t info = word(0);
    const uint32_t baseBits = info & 63, widthBits = info >> 6 & 7, prefixBits = info >> 9 & 15,
                   groupLog2 = info >> 13 & 7, anchors = info >> 16 & 1, quantized = info >> 17 & 1;
    if (info >> 18) bad("reserved bits of Layout_Info");
    if (baseBits > 32 || widthBits > 6 || prefixBits > 9 || groupLog2 > 4) bad("a field width out of range");
    // The end of 2 and 3: Height, Step.
    const BlockPayload::Header head = pl.header(baseBits, anchors, quantized, h);
    const uint64_t headerWords = head.words, step = head.step, topHeight = head.topHeight;
    // 4. Strides and offsets.
    const uint64_t descBits = widthBits + anchors + baseBits + prefixBits;
    // 4 and 5 (zero bits after the anchors): BlockPayload::groups.
    const BlockPayload::Groups gr = pl.groups(w, h, groupLog2, descBits, headerWords, anchors, baseBits,
                                              descBits << 16, "Strides", "Residual_Start");
    const uint64_t B = gr.B, G = gr.G, bxCount = gr.bxCount, byCount = gr.byCount, groupStride = gr.groupStride,
                   groupsPerRow = gr.groupsPerRow, anchorOffset = gr.anchorOffset, residualStart = gr.dataStart;
    // 6. Groups.
    auto pw = [&](uint64_t bx) { return uint32_t(std::min<uint64_t>(B, w - bx * B)); };
    auto ph = [&](uint64_t by) { return uint32_t(std::min<uint64_t>(B, h - by * B)); };
    auto descriptor = [&](uint64_t rec0, uint64_t slot) { return field(p, (rec0 + 1) * 32 + slot * descBits, uint32_t(descBits)); };
    uint64_t cursor = residualStart;
    for (uint64_t by = 0; by < byCount; ++by)
        for (uint64_t gx = 0; gx < groupsPerRow; ++gx) {
            const uint64_t rec0 = headerWords + (by * groupsPerRow + gx) * groupStride;
            if (word(rec0) != cursor) bad("Residual_Offset of group " + str(by * groupsPerRow + gx));
            uint64_t prefix = 0, bits = 0;
            for (uint64_t slot = 0; slot < G; ++slot) {
                const uint64_t d = descriptor(rec0, slot), bx = gx * G + slot;
                if (bx >= bxCount) {
                    if (d) bad("a slot without a block is not zero");
                    continue;
                }
                const uint64_t width = d & ((uint64_t(1) << widthBits) - 1);
                if (width > 32) bad("Width " + str(width));
                if (d >> (widthBits + anchors + baseBits) != prefix) bad("Prefix");
                prefix += width;
                bits += uint64_t(pw(bx)) * ph(by) * width;
            }
            for (uint64_t b = (rec0 + 1) * 32 + G * descBits; b < (rec0 + groupStride) * 32; ++b)
                if (field(p, b, 1)) bad("padding of a group record");
            const uint64_t end = cursor + ceilDiv(bits, 32);
            if (end > nWords - 2) bad("residuals of group " + str(by * groupsPerRow + gx) + " past the payload");
            for (uint64_t b = cursor * 32 + bits; b < end * 32; ++b)
                if (field(p, b, 1)) bad("padding after a group's residuals");
            cursor = end;
        }
    // 7. Size and guard.
    if (cursor + 2 != nWords) bad("size " + str(size) + ", the layout needs " + str(4 * (cursor + 2)));
    if (word(cursor) || word(cursor + 1)) bad("guard not zero");

    // Decoding one sample, for every sample.
    out.resize(uint64_t(w) * h);
    auto anchor = [&](uint64_t i, uint64_t j) { return field(p, anchorOffset * 32 + (j * (bxCount + 1) + i) * baseBits, baseBits); };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const uint64_t bx = x >> log2, by = y >> log2;
            const uint32_t u = uint32_t(x & (B - 1)), v = uint32_t(y & (B - 1));
            const uint64_t rec0 = headerWords + by * word(3) + (bx >> groupLog2) * groupStride;
            const uint64_t d = descriptor(rec0, bx & (G - 1));
            const uint32_t width = uint32_t(d & ((uint64_t(1) << widthBits) - 1));
            const uint64_t mode = anchors ? d >> widthBits & 1 : 0;
            const uint64_t base = d >> (widthBits + anchors) & ((uint64_t(1) << baseBits) - 1);
            const uint64_t prefix = d >> (widthBits + anchors + baseBits);
            const uint32_t bw = pw(bx), bh = ph(by);
            const uint64_t k = bw == B && bh == B ? morton(u, v) : rank(u, v, bw, bh, log2);
            const uint64_t r = field(p, uint64_t(word(rec0)) * 32 + B * bh * prefix + k * width, width);
            uint64_t code;
            if (mode == 0) {
                code = (rec.base + base + r) & 0xFFFFFFFFu;
            } else {
                const uint64_t a00 = anchor(bx, by), a10 = anchor(bx + 1, by), a01 = anchor(bx, by + 1),
                               a11 = anchor(bx + 1, by + 1);
                const uint64_t pred =
                    (a00 * (B - u) * (B - v) + a10 * u * (B - v) + a01 * (B - u) * v + a11 * u * v + B * B / 2) >>
                    (2 * log2);
                code = (rec.base + pred + r - base) & 0xFFFFFFFFu;  // mod 2^32 (unsigned wrap-around)
            }
            out[uint64_t(y) * w + x] = uint32_t(quantized ? std::min(code * step, topHeight) : code);
        }
}

// Codec 5 (format 1.1, feature Codec_5): the Rice codec of format-spec/codec-rice.md,
// checked as its "Validation" says and decoded with "Decoding one sample". Only a file
// that declares Codec_5 in FEAT may use it (checked by the caller).
void decodeRice(const HfRecord& rec, const uint8_t* p, uint64_t size, uint32_t w, uint32_t h,
                std::vector<uint32_t>& out) {
    const BlockPayload pl(p, size, rec.param, "rice payload: ");
    auto bad = [](const std::string& m) { reject(kCorrupt, "rice payload: " + m); };
    auto word = [&](uint64_t i) { return pl.word(i); };
    // 1 (BlockPayload).
    const uint32_t log2 = rec.param;
    const uint64_t nWords = pl.nWords;
    // 2.
    const uint32_t info = word(0);
    const uint32_t baseBits = info & 63, prefixBits = info >> 6 & 31, groupLog2 = info >> 11 & 7,
                   anchors = info >> 14 & 1, quantized = info >> 15 & 1;
    if (info >> 16) bad("reserved bits of Layout_Info");
    if (baseBits > 32 || prefixBits > 24 || groupLog2 > 4) bad("a field width out of range");
    // The end of 2, and 3.
    const BlockPayload::Header head = pl.header(baseBits, anchors, quantized, h);
    const uint64_t headerWords = head.words, step = head.step, topHeight = head.topHeight;
    // 4.
    // 4 and 5: BlockPayload::groups.
    const BlockPayload::Groups gr = pl.groups(w, h, groupLog2, prefixBits, headerWords, anchors, baseBits, 0,
                                              "Group_Stride", "Data_Start");
    const uint64_t B = gr.B, G = gr.G, bxCount = gr.bxCount, byCount = gr.byCount, groupStride = gr.groupStride,
                   groupsPerRow = gr.groupsPerRow, anchorOffset = gr.anchorOffset, dataStart = gr.dataStart;
    // 6. Every block is decoded here, in rank order; heights are filled per cell.
    auto pw = [&](uint64_t bx) { return uint32_t(std::min<uint64_t>(B, w - bx * B)); };
    auto ph = [&](uint64_t by) { return uint32_t(std::min<uint64_t>(B, h - by * B)); };
    auto anchor = [&](uint64_t i, uint64_t j) { return field(p, anchorOffset * 32 + (j * (bxCount + 1) + i) * baseBits, baseBits); };
    const uint64_t limit = (nWords - 2) * 32;
    auto need = [&](uint64_t end) {
        if (end > limit) bad("block data past the payload");
    };
    out.assign(uint64_t(w) * h, 0);
    uint64_t cursor = dataStart;
    for (uint64_t by = 0; by < byCount; ++by)
        for (uint64_t gx = 0; gx < groupsPerRow; ++gx) {
            const uint64_t rec0 = headerWords + (by * groupsPerRow + gx) * groupStride;
            if (word(rec0) != cursor) bad("Data_Offset of group " + str(by * groupsPerRow + gx));
            uint64_t bit = cursor * 32;
            for (uint64_t slot = 0; slot < G; ++slot) {
                const uint64_t prefix = field(p, (rec0 + 1) * 32 + slot * prefixBits, prefixBits), bx = gx * G + slot;
                if (bx >= bxCount) {
                    if (prefix) bad("a slot without a block has a non-zero Prefix");
                    continue;
                }
                if (cursor * 32 + prefix != bit) bad("Prefix of block (" + str(bx) + ", " + str(by) + ")");
                need(bit + anchors + 6);
                const uint64_t mode = anchors ? field(p, bit, 1) : 0;
                bit += anchors;
                const uint64_t K = field(p, bit, 6);
                bit += 6;
                if (K > 33) bad("K " + str(K));
                uint64_t base = 0;
                if (mode == 0) {
                    need(bit + baseBits);
                    base = field(p, bit, baseBits);
                    bit += baseBits;
                }
                const uint32_t bw = pw(bx), bh = ph(by);
                const uint64_t n = uint64_t(bw) * bh;
                std::vector<uint64_t> Z(n, 0);
                if (K <= 32) {
                    need(bit + n * K);
                    const uint64_t lowAt = bit;
                    bit += n * K;
                    for (uint64_t k = 0; k < n; ++k) {
                        uint64_t q = 0;
                        for (;;) {
                            need(bit + 1);
                            if (field(p, bit++, 1)) break;
                            if (++q >= (uint64_t(1) << (32 - K))) bad("a quotient makes a residual of 32 bits or more");
                        }
                        Z[k] = (q << K) + field(p, lowAt + k * K, uint32_t(K));
                    }
                }
                // The cells, by Rank (Morton for full blocks), and their heights.
                for (uint32_t v = 0; v < bh; ++v)
                    for (uint32_t u = 0; u < bw; ++u) {
                        const uint64_t k = bw == B && bh == B ? morton(u, v) : rank(u, v, bw, bh, log2);
                        uint64_t code;
                        if (mode == 0) {
                            code = (rec.base + base + Z[k]) & 0xFFFFFFFFu;
                        } else {
                            const uint64_t a00 = anchor(bx, by), a10 = anchor(bx + 1, by), a01 = anchor(bx, by + 1),
                                           a11 = anchor(bx + 1, by + 1);
                            const uint64_t pred = (a00 * (B - u) * (B - v) + a10 * u * (B - v) + a01 * (B - u) * v +
                                                   a11 * u * v + B * B / 2) >>
                                                  (2 * log2);
                            const uint64_t r = ((Z[k] >> 1) ^ (0 - (Z[k] & 1))) & 0xFFFFFFFFu;  // zigzag inverse
                            code = (rec.base + pred + r) & 0xFFFFFFFFu;
                        }
                        out[(by * B + v) * w + bx * B + u] = uint32_t(quantized ? std::min(code * step, topHeight) : code);
                    }
            }
            for (uint64_t b = (rec0 + 1) * 32 + G * prefixBits; b < (rec0 + groupStride) * 32; ++b)
                if (field(p, b, 1)) bad("padding of a group record");
            const uint64_t end = ceilDiv(bit, 32);
            for (uint64_t b = bit; b < end * 32; ++b)
                if (field(p, b, 1)) bad("padding after a group's data");
            cursor = end;
        }
    // 7.
    if (cursor + 2 != nWords) bad("size " + str(size) + ", the layout needs " + str(4 * (cursor + 2)));
    if (word(cursor) || word(cursor + 1)) bad("guard not zero");
}

// Codec 6 (§15.4, feature Codec_6): Width, Height, Range, then codes in raster order: a
// byte z < 254; 254 and a LEB128 n, n + 2 zeros; 255 and z as a u64; the sample is the prediction
// (0, the left or the upper sample on the first row or column, the median edge detector
// elsewhere) plus the residual that z maps to (even: z / 2, odd: -(z + 1) / 2).
void decodeResiduals(const HfRecord& rec, const uint8_t* p, uint64_t size, uint32_t w, uint32_t h,
                     std::vector<uint32_t>& out) {
    needParamZero(rec, "codec 6");
    if (size < 12 || size % 4) reject(kCorrupt, "codec 6 payload of " + str(size) + " bytes");
    if (le(p, 4) != w || le(p + 4, 4) != h)
        reject(kCorrupt, "codec 6 states " + str(le(p, 4)) + "x" + str(le(p + 4, 4)) + " over a " + str(w) + "x" +
                             str(h) + " owner");
    const uint64_t range = le(p + 8, 4);
    if (rec.base + range > 0xFFFFFFFFu) reject(kCorrupt, "codec 6 Base + Range exceeds 2^32 - 1");
    const uint64_t n = uint64_t(w) * h;
    std::vector<int64_t> d(n);
    uint64_t pos = 12, zeros = 0;
    for (uint64_t y = 0; y < h; ++y)
        for (uint64_t x = 0; x < w; ++x) {
            uint64_t z = 0;
            if (zeros) {
                --zeros;
            } else {
                if (pos >= size) reject(kCorrupt, "codec 6 codes end early");
                z = p[pos++];
                if (z == 254) {  // a run of n + 2 zero residuals, n in LEB128
                    uint64_t run = 0;
                    for (unsigned shift = 0;; shift += 7) {
                        if (pos >= size || shift > 63) reject(kCorrupt, "codec 6 run length past the payload");
                        const uint64_t b = p[pos++];
                        run |= (b & 127) << shift;
                        if (b < 128) {
                            if (b == 0 && shift) reject(kCorrupt, "codec 6 run length not minimal");
                            break;
                        }
                    }
                    const uint64_t left = n - (y * w + x);  // this sample and those after it
                    if (left < 2 || run > left - 2) reject(kCorrupt, "codec 6 zero run past the field's end");
                    zeros = run + 1;
                    z = 0;
                } else if (z == 255) {
                    if (size - pos < 8) reject(kCorrupt, "codec 6 escaped residual past the payload");
                    z = le(p + pos, 8);
                    pos += 8;
                    if (z < 254 || z > 2 * uint64_t(0xFFFFFFFFu)) reject(kCorrupt, "codec 6 escaped residual " + str(z));
                }
            }
            int64_t pred = 0;
            if (y == 0 && x > 0) pred = d[x - 1];
            if (y > 0 && x == 0) pred = d[(y - 1) * w];
            if (y > 0 && x > 0) {
                const int64_t a = d[y * w + x - 1], b = d[(y - 1) * w + x], c = d[(y - 1) * w + x - 1];
                pred = c >= std::max(a, b) ? std::min(a, b) : c <= std::min(a, b) ? std::max(a, b) : a + b - c;
            }
            const int64_t v = pred + (z % 2 ? -int64_t((z + 1) / 2) : int64_t(z / 2));
            if (v < 0 || uint64_t(v) > range) reject(kCorrupt, "codec 6 sample outside [Base, Base + Range]");
            d[y * w + x] = v;
        }
    if (size - pos > 3) reject(kCorrupt, "codec 6 bytes after the last residual");
    for (; pos < size; ++pos)
        if (p[pos]) reject(kCorrupt, "codec 6 padding is not zero");
    out.resize(n);
    for (uint64_t i = 0; i < n; ++i) out[i] = uint32_t(d[i] + rec.base);
}

// Index = Codec id (§7.1); codec 5 only under FEAT Codec_5, codec 6 under Codec_6.
const Codec kCodecs[] = {nullptr, decodeConstant, decodeRaw16, decodeRaw32, decodeBlock, decodeRice, decodeResiduals};

// --- format-spec/codec-brick.md: the bricks of brick intervals (§15.3) ---------------------

// The payload of one brick: checked as codec-brick.md "Checks" says (every failure is
// "corrupt" in a file, §15.3), then decoded whole into its W x H x D values (x fastest).
std::vector<uint32_t> decodeBrick(const uint8_t* p, uint64_t size, uint32_t W, uint32_t H, uint32_t D, uint32_t A) {
    auto bad = [](const std::string& m) { reject(kCorrupt, "brick: " + m); };
    auto align8 = [](uint64_t v) { return (v + 7) / 8 * 8; };
    auto bitWidth = [](uint64_t v) { uint32_t k = 0; for (; v; v >>= 1) ++k; return k; };
    auto zeros = [&](uint64_t from, uint64_t to, const char* what) {
        for (uint64_t i = from; i < to; ++i)
            if (p[i]) bad(std::string(what) + " not zero");
    };
    // Bit field j of width k of the array at byte q (LSB first).
    auto bits = [&](const uint8_t* q, uint64_t j, uint32_t k) {
        uint64_t v = 0;
        for (uint32_t t = 0; t < k; ++t) {
            const uint64_t bit = j * k + t;
            v |= uint64_t(q[bit / 8] >> (bit % 8) & 1) << t;
        }
        return v;
    };
    // The unused bits of the last byte of an array of `nbits` bits at byte q are zero.
    auto zeroTail = [&](uint64_t q, uint64_t nbits, const char* what) {
        if (nbits % 8 && p[q + nbits / 8] >> (nbits % 8)) bad(std::string(what) + " not zero");
    };
    const uint64_t bxN = ceilDiv(W, 4), byN = ceilDiv(H, 4), bzN = ceilDiv(D, 4);
    if (size < 16) bad("shorter than its header");
    // Num_Blocks (a grid of more than 2^64 blocks matches no u64).
    if (bxN * byN > UINT64_MAX / bzN || le(p, 8) != bxN * byN * bzN) bad("Num_Blocks");
    const uint64_t n = bxN * byN * bzN, voxels = uint64_t(W) * H * D;
    const uint32_t layout = p[9];
    if (layout > 3) bad("Layout " + str(layout));
    std::vector<uint32_t> out;  // allocated once the checks passed

    // Layout 3 (column runs): a count per column, offsets per 16 columns, the runs.
    if (layout == 3) {
        const uint32_t ob3 = p[8], vb = p[10], tb = p[11], cb = p[12];
        if (ob3 != 4 && ob3 != 8) bad("Offset_Bytes");
        if (vb > 8 * A) bad("Value_Bits");
        if (tb != bitWidth(D - 1)) bad("Top_Bits");
        if (cb == 0 || cb > bitWidth(D)) bad("Count_Bits");
        if (vb + tb > 57) bad("Run_Bits above 57");
        zeros(13, 16, "reserved byte");
        const uint64_t columns = uint64_t(W) * H, groups = ceilDiv(columns, 16);
        const uint64_t countBytes = ceilDiv(columns * cb, 8), G = align8(16 + countBytes), offsetsEnd = G + (groups + 1) * ob3;
        if (offsetsEnd > size) bad("counts and group offsets do not fit");
        zeroTail(16, columns * cb, "bits after the last count");
        zeros(16 + countBytes, G, "padding after Counts");
        const uint64_t runs = le(p + G + groups * ob3, int(ob3));
        if (runs > voxels) bad("Num_Runs " + str(runs));
        if (ob3 != (runs < (uint64_t(1) << 32) ? 4u : 8u)) bad("Offset_Bytes is not canonical");
        const uint32_t rb = vb + tb;
        const uint64_t R = align8(offsetsEnd), runBytes = ceilDiv(runs * rb, 8);
        if (size != align8(R + runBytes + 8)) bad("size " + str(size));
        zeros(offsetsEnd, R, "padding after Group_Offsets");
        uint64_t pos = 0;
        for (uint64_t c = 0; c < columns; ++c) {
            if (c % 16 == 0 && le(p + G + (c / 16) * ob3, int(ob3)) != pos) bad("Group_Offsets[" + str(c / 16) + "]");
            const uint64_t k = bits(p + 16, c, cb);
            if (k == 0 || k > D) bad("column " + str(c) + " has " + str(k) + " runs");
            pos += k;
        }
        if (pos != runs) bad("the counts do not sum to Num_Runs");
        zeroTail(R, runs * rb, "bits after the last run");
        zeros(R + runBytes, size, "guard or padding");
        // Each run: value in the low Value_Bits bits, last z above them.
        out.resize(size_t(voxels));
        uint64_t r = 0;
        for (uint64_t c = 0; c < columns; ++c) {
            const uint64_t k = bits(p + 16, c, cb);
            uint64_t z = 0, prev = 0;
            for (uint64_t i = 0; i < k; ++i, ++r) {
                const uint64_t field = bits(p + R, r, rb);
                const uint64_t v = vb ? field & (~uint64_t(0) >> (64 - vb)) : 0, last = field >> vb;
                if (last < z || last >= D) bad("column " + str(c) + ": run " + str(i) + " ends at " + str(last));
                if (i && v == prev) bad("column " + str(c) + ": runs " + str(i - 1) + " and " + str(i) + " have one value");
                if (i + 1 == k && last != D - 1) bad("column " + str(c) + ": its last run ends below the top");
                for (; z <= last; ++z) out[size_t(z * columns + c)] = uint32_t(v);
                prev = v;
            }
        }
        return out;
    }

    // Layout 1 (packed): every value at Bits bits, x fastest.
    if (layout == 1) {
        if (p[8]) bad("Offset_Bytes of a packed brick");
        const uint32_t k = p[10];
        if (k > 8 * A) bad("Bits");
        zeros(11, 16, "reserved byte");
        if (k && (voxels / W / H != D || voxels > (size * 8) / k)) bad("the values do not fit");
        const uint64_t valueBytes = ceilDiv(voxels * k, 8);
        if (size != align8(16 + valueBytes + 8)) bad("size " + str(size));
        zeroTail(16, voxels * k, "bits after the last value");
        zeros(16 + valueBytes, size, "guard or padding");
        out.resize(size_t(voxels));
        for (uint64_t i = 0; i < voxels; ++i) out[size_t(i)] = uint32_t(bits(p + 16, i, k));
        return out;
    }

    // Payload sizes of the header bytes (codec-brick.md "Blocks").
    static const uint32_t kWidths[3][8] = {{0, 1, 2, 3, 4, 6, 8, 11}, {0, 1, 2, 3, 5, 8, 12, 19}, {0, 1, 2, 4, 8, 16, 24, 35}};
    const uint32_t* width = kWidths[A == 1 ? 0 : A == 2 ? 1 : 2];
    auto payloadSize = [&](uint8_t hdr) -> int64_t {
        const uint32_t mode = hdr >> 6, q = hdr & 63;
        switch (mode) {
            case 0: return q < 63 ? 0 : A;
            case 1: return q >= 1 && q <= 8 * A ? int64_t(A + 8 * q) : -1;
            case 2: return q <= 8 * A ? int64_t(5 * A + 8 * q) : -1;
            default: return A + (7 * width[q & 7] + 56 * width[q >> 3] + 7) / 8;
        }
    };
    // Each block's header byte and the position of its payload (layouts 0 and 2).
    std::vector<uint8_t> header;
    std::vector<uint64_t> start;
    const uint32_t ob = p[8];
    // Layouts 0 and 2 after their offsets: the data size (the last offset, at byte `last`),
    // canonical Offset_Bytes, the payload's size and the zeros up to the data at P.
    auto dataArrays = [&](uint64_t last, uint64_t offsetsEnd, const char* name, const char* padding, uint64_t& P) {
        const uint64_t dataSize = le(p + last, int(ob));
        if (dataSize > size) bad(name);
        if (ob != (dataSize < (uint64_t(1) << 32) ? 4u : 8u)) bad("Offset_Bytes is not canonical");
        P = align8(offsetsEnd);
        if (size != align8(P + dataSize + 8)) bad("size " + str(size));
        zeros(offsetsEnd, P, padding);
        return dataSize;
    };
    if (layout == 0) {
        if (n > size) bad("more blocks than bytes");
        header.resize(n), start.resize(n);
        const uint64_t groups = ceilDiv(n, 16);
        if (ob != 4 && ob != 8) bad("Offset_Bytes");
        zeros(10, 16, "reserved byte");
        const uint64_t G = align8(16 + n), offsetsEnd = G + (groups + 1) * ob;
        if (offsetsEnd > size) bad("headers and group offsets do not fit");
        zeros(16 + n, G, "padding after Headers");
        uint64_t P = 0;
        const uint64_t dataSize = dataArrays(G + groups * ob, offsetsEnd, "Block_Data_Size", "padding after Group_Offsets", P);
        uint64_t pos = 0;
        for (uint64_t b = 0; b < n; ++b) {
            if (b % 16 == 0 && le(p + G + (b / 16) * ob, int(ob)) != pos) bad("Group_Offsets[" + str(b / 16) + "]");
            const int64_t sz = payloadSize(p[16 + b]);
            if (sz < 0) bad("block " + str(b) + ": header byte " + str(p[16 + b]));
            header[b] = p[16 + b];
            start[b] = P + pos;
            pos += uint64_t(sz);
        }
        if (pos != dataSize) bad("the blocks do not end at Block_Data_Size");
        zeros(P + dataSize, size, "guard or padding");
    } else {  // layout 2: the block dictionary
        if (ob != 4 && ob != 8) bad("Offset_Bytes");
        if (p[11]) bad("reserved byte");
        const uint64_t m = le(p + 12, 4);
        if (m == 0 || m > n) bad("Num_Entries " + str(m));
        const uint32_t k = p[10];
        if (k != bitWidth(m - 1)) bad("Index_Bits");
        if (k && n > (size * 8) / k) bad("the indices do not fit");
        const uint64_t indexBytes = ceilDiv(n * k, 8), E = align8(16 + indexBytes), offsetsEnd = E + (m + 1) * ob;
        if (offsetsEnd > size) bad("indices and entry offsets do not fit");
        zeroTail(16, n * k, "bits after the last index");
        zeros(16 + indexBytes, E, "padding after Indices");
        uint64_t P = 0;
        const uint64_t dataSize = dataArrays(E + m * ob, offsetsEnd, "Entry_Data_Size", "padding after Entry_Offsets", P);
        std::vector<uint64_t> entry(m);
        uint64_t pos = 0;
        for (uint64_t e = 0; e < m; ++e) {
            if (le(p + E + e * ob, int(ob)) != pos) bad("Entry_Offsets[" + str(e) + "]");
            if (pos >= dataSize) bad("entry " + str(e) + " past Entry_Data");
            const int64_t sz = payloadSize(p[P + pos]);
            if (sz < 0) bad("entry " + str(e) + ": header byte " + str(p[P + pos]));
            entry[e] = P + pos;
            pos += 1 + uint64_t(sz);
        }
        if (pos != dataSize) bad("the entries do not end at Entry_Data_Size");
        uint64_t next = 0;  // entries in order of first use, each named
        header.resize(n), start.resize(n);
        for (uint64_t b = 0; b < n; ++b) {
            const uint64_t i = bits(p + 16, b, k);
            if (i > next) bad("block " + str(b) + " names entry " + str(i) + " before entry " + str(next));
            if (i == next) ++next;
            header[b] = p[entry[i]];
            start[b] = entry[i] + 1;
        }
        if (next != m) bad("an entry no block names");
        zeros(P + dataSize, size, "guard or padding");
    }
    // Decoding (codec-brick.md "Blocks").
    out.resize(size_t(voxels));
    auto value = [&](const uint8_t* q, uint32_t bytes) { return le(q, int(bytes)); };
    auto sgn = [&](const uint8_t* q, uint32_t bytes) {
        const uint64_t v = le(q, int(bytes));
        const uint64_t m = uint64_t(1) << (8 * bytes - 1);
        return bytes == 8 ? int64_t(v) : int64_t(v ^ m) - int64_t(m);
    };
    auto unzig = [](uint64_t u) { return int64_t(u >> 1) ^ -int64_t(u & 1); };
    auto inverse8 = [](int64_t (&c)[8]) {
        for (int stride : {4, 2, 1})
            for (int j = 0; j < 8; ++j) {
                if (j & stride) continue;
                const int64_t l = c[j], h = c[j + stride];
                const int64_t b = l - (h >> 1);  // floor(h / 2): arithmetic shift
                c[j] = h + b;
                c[j + stride] = b;
            }
    };
    for (uint64_t b = 0; b < n; ++b) {
        const uint64_t bx = b % bxN, by = b / bxN % byN, bz = b / (bxN * byN);
        const uint8_t hdr = header[b];
        const uint32_t mode = hdr >> 6, q = hdr & 63;
        const uint8_t* pay = p + start[b];
        uint32_t v[64];
        if (mode == 0) {
            for (uint32_t& x : v) x = q < 63 ? q : uint32_t(value(pay, A));
        } else if (mode == 1) {
            for (uint32_t i = 0; i < 64; ++i) v[i] = uint32_t(value(pay, A) + bits(pay + A, i, q));
        } else if (mode == 2) {
            const int64_t base = sgn(pay, 2 * A), gx = sgn(pay + 2 * A, A), gy = sgn(pay + 3 * A, A), gz = sgn(pay + 4 * A, A);
            for (uint32_t i = 0; i < 64; ++i)
                v[i] = uint32_t(uint64_t(base) + uint64_t(gx) * (i & 3) + uint64_t(gy) * (i >> 2 & 3) +
                                uint64_t(gz) * (i >> 4) + bits(pay + 5 * A, i, q));
        } else {
            const uint32_t w1 = width[q >> 3], w2 = width[q & 7];
            int64_t L[8] = {int64_t(value(pay, A))};
            for (uint32_t j = 0; j < 7; ++j) L[j + 1] = unzig(bits(pay + A, j, w2));
            inverse8(L);
            // Level-1 details: field j of width w1 of the array starting 7 w2 bits after the level-2 fields.
            const uint64_t off = 7 * uint64_t(w2);
            for (uint32_t c = 0; c < 8; ++c) {
                int64_t cell[8] = {L[c]};
                for (uint32_t j = 0; j < 7; ++j) {
                    uint64_t u = 0;
                    for (uint32_t t = 0; t < w1; ++t) {
                        const uint64_t bit = off + (7 * c + j) * uint64_t(w1) + t;
                        u |= uint64_t(pay[A + bit / 8] >> (bit % 8) & 1) << t;
                    }
                    cell[j + 1] = unzig(u);
                }
                inverse8(cell);
                for (uint32_t dd = 0; dd < 8; ++dd) {
                    const uint32_t lx = 2 * (c & 1) + (dd & 1), ly = 2 * (c >> 1 & 1) + (dd >> 1 & 1), lz = 2 * (c >> 2) + (dd >> 2);
                    v[lx + 4 * ly + 16 * lz] = uint32_t(cell[dd]);
                }
            }
        }
        for (uint32_t i = 0; i < 64; ++i) {
            const uint64_t x = 4 * bx + (i & 3), y = 4 * by + (i >> 2 & 3), z = 4 * bz + (i >> 4);
            if (x < W && y < H && z < D) out[size_t((z * H + y) * W + x)] = v[i];
        }
    }
    return out;
}

struct File {
    Bytes bytes;
    uint16_t minor = 0;
    uint64_t features = 0;  // FEAT Feature_Bits (0 without FEAT)
    uint32_t w = 0, h = 0, d = 0, typeBytes = 0;
    bool hasNodata = false;
    uint32_t nodata = 0;
    struct Section {
        uint32_t id, flags;
        uint64_t offset, size;
        uint32_t tree;  // Tree_Index, Section_Flags bits 8..15 (0 without Variables)
    };
    std::vector<Section> sections;
    // VARS (§15.2): one entry per variable; empty without Variables.
    struct Var {
        uint32_t typeBytes;
        bool hasNodata;
        uint32_t nodata;
        std::string name;
    };
    std::vector<Var> vars;
    uint32_t tree = 0;  // the tree the arrays below hold
    // Required sections, as arrays.
    std::vector<std::pair<uint32_t, uint32_t>> nodes;      // (First_Child, First_Interval), with sentinel
    std::vector<std::pair<uint32_t, uint32_t>> intervals;  // (Attr, Top)
    std::vector<HfRecord> records;                         // with sentinel
    const uint8_t* hdat = nullptr;
    uint64_t hdatSize = 0;
    std::vector<uint32_t> palette;
    // §15.3: brick records (Z0, Depth, Offset) with the sentinel, BDAT, and per brick its
    // node's rectangle and decoded palette indices (filled by the structural walk).
    struct BrickRecord {
        uint32_t z0, depth;
        uint64_t offset;
    };
    std::vector<BrickRecord> bricks;
    const uint8_t* bdat = nullptr;
    uint64_t bdatSize = 0;
    std::vector<Rect> brickRect;
    std::vector<std::vector<uint32_t>> brickVoxels;
    // Per heightfield: its rectangle and decoded heights (filled by the structural walk).
    std::vector<Rect> hfRect;
    std::vector<std::vector<uint32_t>> heights;

    const Section* find(uint32_t sid) const {  // a section of the current tree, or a shared one
        for (const Section& s : sections)
            if (s.id == sid && s.tree == (kTreeSections.count(sid) ? tree : 0)) return &s;
        return nullptr;
    }
    const uint8_t* at(uint64_t off) const { return bytes.data() + off; }
};

// --- §11.1 steps 1-9, FEAT (§15.1) and VARS (§15.2) -------------------------------------------

void readContainer(File& f) {
    const Bytes& b = f.bytes;
    const uint64_t size = b.size();
    if (std::memcmp(b.data(), kMagic, size_t(std::min<uint64_t>(size, 8))) != 0) reject(kBadMagic, "magic");
    if (size < kHeaderBytes) reject(kTruncated, "file shorter than the header");
    const uint16_t major = uint16_t(le(f.at(8), 2));
    f.minor = uint16_t(le(f.at(10), 2));
    if (major != 1) reject(kUnsupportedVersion, "Version_Major " + str(major));
    const uint64_t count = le(f.at(36), 4);
    if (count > kMaxSections) reject(kLimitExceeded, "Section_Count " + str(count));
    const uint64_t dirEnd = kHeaderBytes + kEntryBytes * count;
    if (dirEnd > size) reject(kTruncated, "directory runs past the end");
    Bytes covered(b.begin(), b.begin() + 56);
    covered.insert(covered.end(), b.begin() + kHeaderBytes, b.begin() + std::ptrdiff_t(dirEnd));
    if (XXH64(covered.data(), covered.size(), 0) != le(f.at(56), 8)) reject(kChecksumMismatch, "Header_Checksum");

    const uint64_t fileSize = le(f.at(48), 8);
    if (fileSize > size) reject(kTruncated, "File_Size " + str(fileSize) + " > " + str(size));
    if (fileSize < size) reject(kCorrupt, "File_Size " + str(fileSize) + " < " + str(size));
    if (le(f.at(40), 8) != kHeaderBytes) reject(kCorrupt, "Directory_Offset");
    const uint32_t flags = uint32_t(le(f.at(12), 4));
    if (flags & kReservedFlags) reject(kCorrupt, "reserved Header_Flags bits");
    f.typeBytes = b[28];
    if (f.typeBytes != 1 && f.typeBytes != 2 && f.typeBytes != 4) reject(kCorrupt, "Attribute_Type");
    if (b[29] | b[30] | b[31]) reject(kCorrupt, "reserved header bytes");
    const uint64_t maxValue = f.typeBytes == 4 ? 0xFFFFFFFFu : (1u << (8 * f.typeBytes)) - 1;
    f.hasNodata = flags & 1u;
    f.nodata = uint32_t(le(f.at(32), 4));
    if (!f.hasNodata && f.nodata != 0) reject(kCorrupt, "Nodata_Value without Has_Nodata");
    if (f.nodata > maxValue) reject(kCorrupt, "Nodata_Value does not fit the type");
    f.w = uint32_t(le(f.at(16), 4));
    f.h = uint32_t(le(f.at(20), 4));
    f.d = uint32_t(le(f.at(24), 4));
    if (!f.w || !f.h || !f.d) reject(kCorrupt, "a zero dimension");
    // w * h * d * Attribute_Type must be below 2^63 (w * h and d * Attribute_Type fit 64 bits).
    const uint64_t columns = uint64_t(f.w) * f.h, perColumn = uint64_t(f.d) * f.typeBytes;
    if (columns > ((uint64_t(1) << 63) - 1) / perColumn) reject(kDimsOverflow, "dimensions overflow");

    uint64_t end = dirEnd;
    std::set<std::pair<uint32_t, uint32_t>> seen;  // (Section_Id, Tree_Index)
    for (uint64_t i = 0; i < count; ++i) {
        const uint8_t* e = f.at(kHeaderBytes + kEntryBytes * i);
        File::Section s{uint32_t(le(e, 4)), uint32_t(le(e + 4, 4)), le(e + 8, 8), le(e + 16, 8), 0};
        s.tree = s.flags >> 8 & 0xFF;
        const std::string where = "section " + idText(s.id);
        if (s.flags & kReservedFlags) reject(kCorrupt, where + ": reserved Section_Flags bits");
        if (s.offset != align64(end)) reject(kCorrupt, where + ": Section_Offset is not canonical");
        if (s.size > size - s.offset) reject(kTruncated, where + ": runs past the end");
        if (!seen.insert({s.id, s.tree}).second) reject(kCorrupt, where + ": duplicate");
        if (!kKnownSections.count(s.id) && (s.flags & kRequired)) reject(kUnknownRequiredSection, where);
        end = s.offset + s.size;
        f.sections.push_back(s);
    }
    if (end != size) reject(kCorrupt, "bytes after the last section");
    uint64_t pos = dirEnd;
    for (const File::Section& s : f.sections) {
        for (uint64_t p = pos; p < s.offset; ++p)
            if (b[p]) reject(kCorrupt, "non-zero padding at " + str(p));
        pos = s.offset + s.size;
    }
    for (uint64_t i = 0; i < count; ++i) {
        const File::Section& s = f.sections[i];
        if (XXH64(f.at(s.offset), s.size, 0) != le(f.at(kHeaderBytes + kEntryBytes * i + 24), 8))
            reject(kChecksumMismatch, "section " + idText(s.id));
    }

    // §15.1: FEAT, 64 bytes, only in a file of minor version 1 or later.
    if (const File::Section* feat = f.find(id("FEAT"))) {
        if (f.minor < 1) reject(kCorrupt, "FEAT section in a file of minor version 0");
        if (!(feat->flags & kRequired)) reject(kCorrupt, "FEAT without the Required flag");
        if (feat->size != 64) reject(kCorrupt, "FEAT size " + str(feat->size));
        f.features = le(f.at(feat->offset), 8);
        if (f.features == 0) reject(kCorrupt, "FEAT Feature_Bits is zero");
        for (uint64_t i = 8; i < 64; ++i)
            if (f.bytes[feat->offset + i]) reject(kCorrupt, "FEAT reserved byte " + str(i));
        if (f.features & ~kKnownFeatures) reject(kUnsupportedVersion, "FEAT Feature_Bits " + str(f.features));
    }
    // §15.5: every section with Compressed set is a 16-byte header and a raw LZMA2 stream;
    // its content is appended to the bytes (past the file's end) and the section points there.
    if (f.features & kFeatureCompressed) {
        bool any = false;
        for (File::Section& s : f.sections) {
            if (!(s.flags & kCompressedFlag)) continue;
            const std::string where = "compressed section " + idText(s.id);
            if (s.id == id("FEAT")) reject(kCorrupt, "FEAT is compressed");
            if (s.size < 16) reject(kCorrupt, where + ": header");
            const uint64_t method = le(f.at(s.offset), 4), dict = le(f.at(s.offset + 4), 4),
                           n = le(f.at(s.offset + 8), 8);
            if (method != 1) reject(kCorrupt, where + ": Compression " + str(method));
            if (n == 0) reject(kCorrupt, where + ": Uncompressed_Size 0");
            uint64_t cap = 4096;
            while (cap < n && cap < (uint64_t(1) << 26)) cap <<= 1;
            if (dict < 4096 || dict > (uint64_t(1) << 26) || (dict & (dict - 1)) || dict > cap)
                reject(kCorrupt, where + ": Dictionary_Size " + str(dict));
            if (n > (uint64_t(1) << 34)) reject(kLimitExceeded, where + ": Uncompressed_Size " + str(n));
            lzma_options_lzma opt{};
            opt.dict_size = uint32_t(dict);
            lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
            lzma_stream strm = LZMA_STREAM_INIT;
            if (lzma_raw_decoder(&strm, filters) != LZMA_OK) reject(kCorrupt, where + ": LZMA2 decoder");
            Bytes out;
            const Bytes in(f.bytes.begin() + std::ptrdiff_t(s.offset + 16), f.bytes.begin() + std::ptrdiff_t(s.offset + s.size));
            strm.next_in = in.data();
            strm.avail_in = in.size();
            lzma_ret ret = LZMA_OK;
            uint8_t chunk[1 << 16];
            while (ret == LZMA_OK) {
                strm.next_out = chunk;
                strm.avail_out = sizeof chunk;
                ret = lzma_code(&strm, LZMA_FINISH);
                out.insert(out.end(), chunk, chunk + (sizeof chunk - strm.avail_out));
                if (out.size() > n) break;
                if (ret == LZMA_OK && strm.avail_in == 0 && strm.avail_out != 0) break;
            }
            const bool ended = ret == LZMA_STREAM_END && strm.avail_in == 0;
            lzma_end(&strm);
            if (!ended || out.size() != n) reject(kCorrupt, where + ": LZMA2 stream does not decode to its size");
            const uint64_t at = align64(f.bytes.size());
            f.bytes.resize(at, 0);
            f.bytes.insert(f.bytes.end(), out.begin(), out.end());
            s.offset = at, s.size = n;
            any = true;
        }
        if (!any) reject(kCorrupt, "Compressed_Sections declared, no section compressed");
    }
    // §15.2: without Variables, Tree_Index is not read and ids are unique; with it, VARS.
    if (!(f.features & kFeatureVariables)) {
        std::set<uint32_t> ids;
        for (File::Section& s : f.sections) {
            if (!ids.insert(s.id).second) reject(kCorrupt, "section " + idText(s.id) + ": duplicate");
            s.tree = 0;
        }
        if (f.find(id("VARS"))) reject(kCorrupt, "VARS in a file whose FEAT does not declare Variables");
        return;
    }
    const File::Section* vs = f.find(id("VARS"));
    if (!vs) reject(kCorrupt, "Variables declared, VARS missing");
    Cursor c{f.at(vs->offset), vs->size, 0, "VARS"};
    const uint64_t n = c.get(4, "Variable_Count");
    if (n == 0 || n > 256) reject(kCorrupt, "VARS Variable_Count " + str(n));
    if (n * 32 > c.left()) reject(kCorrupt, "VARS Variable_Count cannot fit");
    for (uint64_t k = 0; k < n; ++k) {
        File::Var v;
        if (c.get(1, "Tree_Index") != k) reject(kCorrupt, "VARS Tree_Index of variable " + str(k));
        v.typeBytes = uint32_t(c.get(1, "Attribute_Type"));
        if (v.typeBytes != 1 && v.typeBytes != 2 && v.typeBytes != 4) reject(kCorrupt, "VARS Attribute_Type");
        const uint64_t flags = c.get(1, "Variable_Flags");
        if (flags > 1) reject(kCorrupt, "VARS reserved Variable_Flags bits");
        if (c.get(1, "Reserved")) reject(kCorrupt, "VARS reserved byte");
        v.hasNodata = flags & 1;
        v.nodata = uint32_t(c.get(4, "Nodata_Value"));
        if (!v.hasNodata && v.nodata) reject(kCorrupt, "VARS Nodata_Value without Has_Nodata");
        if (v.typeBytes < 4 && v.nodata >> (8 * v.typeBytes)) reject(kCorrupt, "VARS Nodata_Value does not fit");
        double scale, offset;
        const uint64_t sb = c.get(8, "Scale_Factor");
        std::memcpy(&scale, &sb, 8);
        if (!std::isfinite(scale) || scale == 0) reject(kCorrupt, "VARS Scale_Factor");
        const uint64_t ob = c.get(8, "Add_Offset");
        std::memcpy(&offset, &ob, 8);
        if (!std::isfinite(offset)) reject(kCorrupt, "VARS Add_Offset");
        v.name = c.text("Name");
        if (v.name.empty() || v.name.size() > 255) reject(kCorrupt, "VARS Name length " + str(v.name.size()));
        for (const File::Var& o : f.vars)
            if (o.name == v.name) reject(kCorrupt, "VARS Name '" + v.name + "' twice");
        if (c.text("Units").size() > 255) reject(kCorrupt, "VARS Units length");
        f.vars.push_back(v);
    }
    if (c.left() && f.minor <= 1) reject(kCorrupt, "VARS trailing bytes");
    const File::Var& v0 = f.vars[0];
    if (v0.typeBytes != f.typeBytes || v0.hasNodata != f.hasNodata || v0.nodata != f.nodata)
        reject(kCorrupt, "VARS variable 0 differs from the header");
    for (const File::Section& s : f.sections) {
        if (kTreeSections.count(s.id) && s.tree >= n)
            reject(kCorrupt, "section " + idText(s.id) + ": Tree_Index " + str(s.tree) + " names no variable");
        if (!kTreeSections.count(s.id) && kKnownSections.count(s.id) && s.tree)
            reject(kCorrupt, "section " + idText(s.id) + ": Tree_Index on a shared section");
    }
}

// --- §11.1 step 10 for one tree: its required sections, as arrays ----------------------------

void loadTree(File& f, uint32_t k) {
    f.tree = k;
    if (!f.vars.empty()) {
        f.typeBytes = f.vars[k].typeBytes;
        f.hasNodata = f.vars[k].hasNodata;
        f.nodata = f.vars[k].nodata;
    }
    f.nodes.clear(), f.intervals.clear(), f.records.clear(), f.palette.clear();
    auto required = [&](const char (&name)[5], uint64_t record) -> const File::Section& {
        const File::Section* s = f.find(id(name));
        if (!s) reject(kCorrupt, std::string("missing section ") + name + " of tree " + str(f.tree));
        if (s->size % record) reject(kCorrupt, std::string("section ") + name + " size");
        return *s;
    };
    const auto& tree = required("TREE", 8);
    const auto& gstk = required("GSTK", 8);
    const auto& hdir = required("HDIR", 16);
    const auto& hdat = required("HDAT", 4);
    const auto& palt = required("PALT", 4);
    for (uint64_t i = 0; i < tree.size / 8; ++i)
        f.nodes.emplace_back(uint32_t(le(f.at(tree.offset + 8 * i), 4)), uint32_t(le(f.at(tree.offset + 8 * i + 4), 4)));
    for (uint64_t i = 0; i < gstk.size / 8; ++i)
        f.intervals.emplace_back(uint32_t(le(f.at(gstk.offset + 8 * i), 4)),
                                 uint32_t(le(f.at(gstk.offset + 8 * i + 4), 4)));
    for (uint64_t i = 0; i < hdir.size / 16; ++i) {
        const uint8_t* r = f.at(hdir.offset + 16 * i);
        f.records.push_back({r[0], r[1], r[2], r[3], uint32_t(le(r + 4, 4)), le(r + 8, 8)});
    }
    f.hdat = f.at(hdat.offset);
    f.hdatSize = hdat.size;
    for (uint64_t i = 0; i < palt.size / 4; ++i) f.palette.push_back(uint32_t(le(f.at(palt.offset + 4 * i), 4)));
    // §15.3: a tree's BDIR and BDAT, together, only when FEAT declares Brick_Intervals.
    f.bricks.clear(), f.bdat = nullptr, f.bdatSize = 0;
    const File::Section* bdir = f.find(id("BDIR"));
    const File::Section* bdat = f.find(id("BDAT"));
    if (!(f.features & kFeatureBricks)) {
        if (bdir || bdat) reject(kCorrupt, "BDIR or BDAT without FEAT Brick_Intervals");
    } else if (bdir || bdat) {
        if (!bdir || !bdat) reject(kCorrupt, "BDIR without BDAT or BDAT without BDIR");
        if (bdir->size % 16 || bdir->size < 32) reject(kCorrupt, "BDIR size " + str(bdir->size));
        for (uint64_t i = 0; i < bdir->size / 16; ++i) {
            const uint8_t* r = f.at(bdir->offset + 16 * i);
            f.bricks.push_back({uint32_t(le(r, 4)), uint32_t(le(r + 4, 4)), le(r + 8, 8)});
        }
        f.bdat = f.at(bdat->offset);
        f.bdatSize = bdat->size;
    }
}

// §15.3, I4: every brick voxel of the current tree is a palette index (after decodeVolume).
void checkBrickVoxels(const File& f) {
    for (const auto& voxels : f.brickVoxels)
        for (uint32_t v : voxels)
            if (v >= f.palette.size()) reject(kInvariantViolation, "a brick voxel outside the palette");
}

// --- §11.2: structural checks ---------------------------------------------------------------

void checkStructure(File& f) {
    if (f.nodes.size() < 2) reject(kCorrupt, "no root node");
    if (f.records.empty()) reject(kCorrupt, "no heightfield sentinel");
    const uint64_t numNodes = f.nodes.size() - 1, numHf = f.records.size() - 1;
    if (numNodes >= kWildcard) reject(kCorrupt, "too many nodes");
    if (f.nodes[numNodes] != std::make_pair(0u, uint32_t(f.intervals.size())) ||
        f.intervals.size() >= (uint64_t(1) << 32))
        reject(kCorrupt, "tree sentinel");
    if (f.nodes[0].second != 0) reject(kCorrupt, "root First_Interval");
    for (uint64_t n = 0; n < numNodes; ++n)
        if (f.nodes[n + 1].second < f.nodes[n].second) reject(kCorrupt, "First_Interval decreases");
    const uint64_t maxValue = f.typeBytes == 4 ? 0xFFFFFFFFu : (1u << (8 * f.typeBytes)) - 1;
    for (size_t i = 0; i < f.palette.size(); ++i) {
        if (f.palette[i] > maxValue) reject(kCorrupt, "palette value does not fit the type");
        if (i && f.palette[i] <= f.palette[i - 1]) reject(kCorrupt, "palette not ascending");
    }
    for (uint64_t i = 0; i <= numHf; ++i) {
        const HfRecord& r = f.records[i];
        if (r.flags) reject(kCorrupt, "heightfield Flags");
        if (r.offset % 4) reject(kCorrupt, "heightfield Offset alignment");
        if (i < numHf && f.records[i + 1].offset < r.offset) reject(kCorrupt, "heightfield offsets decrease");
    }
    if (f.records[0].offset != 0) reject(kCorrupt, "first heightfield Offset is not 0");
    const HfRecord& s = f.records[numHf];
    if (s.codec || s.depth || s.param || s.base || s.offset != f.hdatSize) reject(kCorrupt, "heightfield sentinel");
    // §15.3: the brick directory.
    const uint64_t numBricks = f.bricks.empty() ? 0 : f.bricks.size() - 1;
    if (numBricks >= 0x7FFFFFFFu) reject(kCorrupt, "too many bricks");
    for (uint64_t i = 0; i < f.bricks.size(); ++i) {
        const File::BrickRecord& b = f.bricks[i];
        if (b.offset % 8) reject(kCorrupt, "brick Offset alignment");
        if (i < numBricks && f.bricks[i + 1].offset < b.offset) reject(kCorrupt, "brick offsets decrease");
        if (i < numBricks && (b.depth == 0 || uint64_t(b.z0) + b.depth > f.d)) reject(kCorrupt, "brick z range");
    }
    if (numBricks) {
        if (f.bricks[0].offset != 0) reject(kCorrupt, "first brick Offset is not 0");
        const File::BrickRecord& bs = f.bricks[numBricks];
        if (bs.z0 || bs.depth || bs.offset != f.bdatSize) reject(kCorrupt, "brick sentinel");
    }
    f.brickRect.assign(numBricks, Rect{0, 0, 0, 0});
    f.brickVoxels.assign(numBricks, {});
    std::vector<bool> named(numBricks, false);

    // Depth-first, pre-order, children in index order (§11.2, S6).
    f.hfRect.assign(numHf, Rect{0, 0, 0, 0});
    f.heights.assign(numHf, {});
    std::vector<bool> reached(numNodes, false);
    std::vector<int64_t> owner(numHf, -1);
    struct Item {
        uint32_t node;
        std::vector<uint32_t> path;  // the nodes from the root to here
        std::vector<Rect> rects;
    };
    std::vector<Item> stack{{0, {0}, {Rect{0, 0, f.w, f.h}}}};
    reached[0] = true;
    while (!stack.empty()) {
        Item it = std::move(stack.back());
        stack.pop_back();
        const uint32_t n = it.node;
        const Rect r = it.rects.back();
        const uint32_t depth = uint32_t(it.path.size() - 1);
        const uint32_t first = f.nodes[n].first;
        const bool leaf = first == 0;
        if (!leaf) {
            const std::vector<Rect> kids = children(r);
            if (kids.empty()) reject(kCorrupt, "a 1 x 1 node with children");
            if (first <= n) reject(kTreeCycle, "child link does not point forward");
            if (uint64_t(first) + kids.size() > numNodes) reject(kCorrupt, "children out of range");
            for (uint32_t k = 0; k < kids.size(); ++k) {
                if (reached[first + k]) reject(kTreeCycle, "node reached twice");
                reached[first + k] = true;
            }
            for (uint32_t k = uint32_t(kids.size()); k-- > 0;) {
                Item c{first + k, it.path, it.rects};
                c.path.push_back(first + k);
                c.rects.push_back(kids[k]);
                stack.push_back(std::move(c));
            }
        }
        for (uint32_t i = f.nodes[n].second; i < f.nodes[n + 1].second; ++i) {
            const auto [attr, top] = f.intervals[i];
            if (attr == kWildcard) {
                if (leaf) reject(kCorrupt, "wildcard in a leaf");
            } else if (attr >= kBrickAttr) {
                const uint32_t k = attr - kBrickAttr;
                if (k >= numBricks) reject(kCorrupt, "Brick_Index outside the brick directory");
                if (named[k]) reject(kCorrupt, "a brick named twice");
                named[k] = true;
                const File::BrickRecord& b = f.bricks[k];
                f.brickVoxels[k] = decodeBrick(f.bdat + b.offset, f.bricks[k + 1].offset - b.offset, r.w, r.h, b.depth, f.typeBytes);
                f.brickRect[k] = r;
            } else if (attr >= f.palette.size()) {
                reject(kCorrupt, "Attr outside the palette");
            }
            if (top & kInline) continue;
            if (top >= numHf) reject(kCorrupt, "Top outside the heightfield directory");
            const HfRecord& rec = f.records[top];
            if (rec.depth > depth) reject(kCorrupt, "heightfield Depth below the referencing node");
            const uint32_t own = it.path[rec.depth];
            if (owner[top] == own) continue;
            if (owner[top] >= 0) reject(kCorrupt, "heightfield owned by two nodes");
            owner[top] = own;
            const Rect dom = it.rects[rec.depth];
            if (rec.codec >= std::size(kCodecs) || !kCodecs[rec.codec])
                reject(kUnknownCodec, "heightfield codec " + str(rec.codec));
            if (rec.codec == 5 && !(f.features & kFeatureCodec5))
                reject(kCorrupt, "heightfield codec 5 in a file whose FEAT does not declare Codec_5");
            if (rec.codec == 6 && !(f.features & kFeatureCodec6))
                reject(kCorrupt, "heightfield codec 6 in a file whose FEAT does not declare Codec_6");
            kCodecs[rec.codec](rec, f.hdat + rec.offset, f.records[top + 1].offset - rec.offset, dom.w, dom.h,
                               f.heights[top]);
            f.hfRect[top] = dom;
        }
    }
    for (uint64_t n = 0; n < numNodes; ++n)
        if (!reached[n]) reject(kCorrupt, "unreachable node");
    for (uint64_t i = 0; i < numHf; ++i)
        if (owner[i] < 0) reject(kCorrupt, "unreferenced heightfield");
    for (uint64_t i = 0; i < numBricks; ++i)
        if (!named[i]) reject(kCorrupt, "a brick no interval names");
}

// --- §6.6, §6.7: the optional sections this decoder knows --------------------------------------

void checkOptional(const File& f) {
    const bool newerMinor = f.minor > 0;  // a 1.x file with x > 0 may append fields
    const uint64_t maxValue = f.typeBytes == 4 ? 0xFFFFFFFFu : (1u << (8 * f.typeBytes)) - 1;
    if (const File::Section* s = f.find(id("ATTR"))) {
        Cursor c{f.at(s->offset), s->size, 0, "ATTR"};
        const uint64_t count = c.get(4, "Entry_Count");
        if (count * 16 > c.left()) reject(kCorrupt, "ATTR Entry_Count cannot fit");
        int64_t previous = -1;
        for (uint64_t i = 0; i < count; ++i) {
            const uint64_t value = c.get(4, "Value");
            if (value > maxValue) reject(kCorrupt, "ATTR Value does not fit the type");
            c.get(4, "RGBA");
            c.text("Name");
            const uint64_t props = c.get(4, "Property_Count");
            if (props * 8 > c.left()) reject(kCorrupt, "ATTR Property_Count cannot fit");
            for (uint64_t p = 0; p < props; ++p) {
                c.text("Property_Key");
                c.text("Property_Value");
            }
            if (int64_t(value) <= previous) reject(kCorrupt, "ATTR values not ascending");
            previous = int64_t(value);
        }
        if (c.left() && !newerMinor) reject(kCorrupt, "ATTR trailing bytes");
    }
}

void checkGeor(const File& f) {
    const bool newerMinor = f.minor > 0;
    if (const File::Section* s = f.find(id("GEOR"))) {
        Cursor c{f.at(s->offset), s->size, 0, "GEOR"};
        double m[16];
        for (double& v : m) {
            const uint64_t bits = c.get(8, "Voxel_To_Crs");
            std::memcpy(&v, &bits, 8);
        }
        for (double v : m)
            if (!std::isfinite(v)) reject(kCorrupt, "GEOR matrix entry not finite");
        if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1) reject(kCorrupt, "GEOR last row");
        c.get(4, "Epsg_Code");
        const uint64_t vertical = c.get(1, "Vertical_Axis");
        const uint64_t reserved = c.get(3, "Reserved");
        if (vertical > 1) reject(kCorrupt, "GEOR Vertical_Axis");
        if (reserved) reject(kCorrupt, "GEOR reserved bytes");
        c.text("Wkt");
        c.text("Vertical_Datum");
        c.text("Linear_Unit");
        if (c.left() && !newerMinor) reject(kCorrupt, "GEOR trailing bytes");
    }
}

// --- §6.9: the MIPS section (format-spec/mipmaps.md) ---------------------------------------

// One record's levels, as the layout check of mipmaps.md "Validation" found them.
struct MipRecord {
    uint32_t levels = 0, first = 0, valueBytes = 0, base = 0;
    std::vector<uint64_t> levelAt;  // word index of each level's texels
};

uint32_t topLevel(uint32_t w, uint32_t h) {  // L = ceil(log2(max(w, h)))
    uint32_t l = 0;
    while (((uint64_t(w) + (uint64_t(1) << l) - 1) >> l) > 1 || ((uint64_t(h) + (uint64_t(1) << l) - 1) >> l) > 1) ++l;
    return l;
}
uint64_t levelSide(uint32_t n, uint32_t l) { return (uint64_t(n) + (uint64_t(1) << l) - 1) >> l; }

// Checks the layout of the MIPS section (every violation is "corrupt"); returns its records.
std::vector<MipRecord> checkMipmaps(const File& f, const File::Section& s) {
    auto bad = [](const std::string& m) { reject(kCorrupt, "MIPS: " + m); };
    const uint8_t* p = f.at(s.offset);
    auto word = [&](uint64_t i) { return uint32_t(le(p + 4 * i, 4)); };
    // 1. Size, header, directory.
    if (s.size % 4 || s.size < 16) bad("size " + str(s.size));
    const uint64_t nWords = s.size / 4, n = f.records.size() - 1;
    if (word(0) != 1) bad("Mips_Version " + str(word(0)));
    if (word(1) != n) bad("Record_Count " + str(word(1)) + " for " + str(n) + " heightfield records");
    if (word(2) || word(3)) bad("reserved header words");
    if (4 + 4 * n > nWords) bad("the directory does not fit");
    // 2. Entries, with the running cursor; 3. the end.
    std::vector<MipRecord> out(n);
    uint64_t cursor = 4 + 4 * n;
    for (uint64_t r = 0; r < n; ++r) {
        const uint64_t e = 4 + 4 * r;
        const uint32_t offset = word(e), info = word(e + 1);
        MipRecord& m = out[r];
        m.levels = info & 0xFF, m.first = info >> 8 & 0xFF, m.valueBytes = info >> 16 & 0xFF, m.base = word(e + 2);
        if (info >> 24 || word(e + 3)) bad("entry " + str(r) + ": reserved bits");
        if (f.records[r].codec == 1) {  // constant (every record is referred to: §11.2 S8)
            if (offset || info || m.base) bad("entry " + str(r) + " of a constant heightfield is not zero");
            m.levels = 0;
            continue;
        }
        const Rect& dom = f.hfRect[r];
        const uint32_t top = topLevel(dom.w, dom.h);
        if (m.first > top || m.levels != top - m.first + 1)
            bad("entry " + str(r) + ": " + str(m.levels) + " levels from level " + str(m.first) + " for a " +
                str(dom.w) + " x " + str(dom.h) + " domain");
        if (m.valueBytes != 1 && m.valueBytes != 2 && m.valueBytes != 4) bad("entry " + str(r) + ": Value_Bytes");
        if (offset != cursor) bad("entry " + str(r) + ": Data_Offset " + str(offset) + ", expected " + str(cursor));
        if (cursor + m.levels > nWords) bad("entry " + str(r) + ": the level table does not fit");
        uint64_t at = cursor + m.levels;
        for (uint32_t k = 0; k < m.levels; ++k) {
            if (word(cursor + k) != at) bad("entry " + str(r) + ": Level_Table word " + str(k));
            m.levelAt.push_back(at);
            const uint64_t texels = levelSide(dom.w, m.first + k) * levelSide(dom.h, m.first + k);
            at += ceilDiv(texels * 2 * m.valueBytes, 4);
            if (at > nWords) bad("entry " + str(r) + ": level " + str(m.first + k) + " does not fit");
            if (m.valueBytes == 1 && texels % 2 && word(at - 1) >> 16) bad("entry " + str(r) + ": padding");
        }
        cursor = at;
    }
    if (cursor != nWords) bad("the section is " + str(s.size) + " bytes, its layout " + str(4 * cursor));
    return out;
}

// Full validation of MIPS: every texel holds the minimum and maximum of its footprint.
void checkMipmapValues(const File& f, const File::Section& s, const std::vector<MipRecord>& mips) {
    const uint8_t* p = f.at(s.offset);
    auto word = [&](uint64_t i) { return uint32_t(le(p + 4 * i, 4)); };
    for (uint64_t r = 0; r < mips.size(); ++r) {
        const MipRecord& m = mips[r];
        const Rect& dom = f.hfRect[r];
        for (uint32_t k = 0; k < m.levels; ++k) {
            const uint32_t l = m.first + k;
            const uint64_t tw = levelSide(dom.w, l), th = levelSide(dom.h, l);
            for (uint64_t j = 0; j < th; ++j)
                for (uint64_t i = 0; i < tw; ++i) {
                    const uint64_t t = j * tw + i, at = m.levelAt[k];
                    uint64_t mn, mx;
                    if (m.valueBytes == 1) {
                        const uint32_t half = word(at + t / 2) >> (16 * (t % 2));
                        mn = half & 0xFF, mx = half >> 8 & 0xFF;
                    } else if (m.valueBytes == 2) {
                        mn = word(at + t) & 0xFFFF, mx = word(at + t) >> 16;
                    } else {
                        mn = word(at + 2 * t), mx = word(at + 2 * t + 1);
                    }
                    uint64_t lo = UINT64_MAX, hi = 0;
                    for (uint64_t y = j << l; y < std::min<uint64_t>((j + 1) << l, dom.h); ++y)
                        for (uint64_t x = i << l; x < std::min<uint64_t>((i + 1) << l, dom.w); ++x) {
                            const uint64_t v = f.heights[r][y * dom.w + x];
                            lo = std::min(lo, v), hi = std::max(hi, v);
                        }
                    if (mn + m.base != lo || mx + m.base != hi)
                        reject(kInvariantViolation, "MIPS: heightfield " + str(r) + " level " + str(l) + " texel (" +
                                                        str(i) + ", " + str(j) + ") holds [" + str(mn + m.base) +
                                                        ", " + str(mx + m.base) + "], its footprint [" + str(lo) +
                                                        ", " + str(hi) + "]");
                }
        }
    }
}

// --- §9.2 column decoding with the invariant of §10 ----------------------------------------

struct ColumnDecoder {
    const File& f;
    uint32_t x, y;
    std::vector<uint32_t> values;  // the column, z = 0 .. d-1
    std::vector<Rect> path;        // rectangles from the root to the current node

    uint32_t top(uint32_t t) const {
        if (t & kInline) return t & ~kInline;
        const Rect& r = f.hfRect[t];
        return f.heights[t][uint64_t(y - r.y0) * r.w + (x - r.x0)];
    }

    // Fills [lo, hi) from node n (§9.2), checking that its tops never decrease and reach hi.
    void fill(uint32_t n, uint32_t lo, uint32_t hi) {
        const uint32_t b = f.nodes[n].second, e = f.nodes[n + 1].second;
        if (b == e) return descend(n, lo, hi);
        uint32_t bottom = 0;
        for (uint32_t i = b; i < e; ++i) {
            const uint32_t t = top(f.intervals[i].second);
            if (t > f.d) reject(kInvariantViolation, "a top above d");
            if (t < bottom) reject(kInvariantViolation, "tops decrease");
            const uint32_t z0 = std::max(bottom, lo), z1 = std::min(t, hi);
            if (z0 < z1) {
                const uint32_t attr = f.intervals[i].first;
                if (attr == kWildcard) {
                    descend(n, z0, z1);
                } else if (attr >= kBrickAttr) {  // §15.3: voxel by voxel from the brick, I4
                    const File::BrickRecord& b = f.bricks[attr - kBrickAttr];
                    const Rect& r = path.back();
                    if (z0 < b.z0 || z1 - b.z0 > b.depth) reject(kInvariantViolation, "a brick interval outside its brick");
                    for (uint32_t z = z0; z < z1; ++z) {
                        const uint32_t v = f.brickVoxels[attr - kBrickAttr][(uint64_t(z - b.z0) * r.h + (y - r.y0)) * r.w + (x - r.x0)];
                        if (v >= f.palette.size()) reject(kInvariantViolation, "a brick voxel outside the palette");
                        values[z] = f.palette[v];
                    }
                } else {
                    std::fill(values.begin() + z0, values.begin() + z1, f.palette[attr]);
                }
            }
            bottom = t;
        }
        if (bottom < hi) reject(kInvariantViolation, "the column is not covered up to " + str(hi));
        if (path.size() == 1 && bottom != f.d) reject(kInvariantViolation, "the root does not end at d");
    }
    void descend(uint32_t n, uint32_t lo, uint32_t hi) {
        if (f.nodes[n].first == 0) reject(kInvariantViolation, "nothing resolves [" + str(lo) + ", " + str(hi) + ")");
        const std::vector<Rect> kids = children(path.back());
        for (uint32_t k = 0; k < kids.size(); ++k) {
            const Rect& c = kids[k];
            if (x - c.x0 < c.w && y - c.y0 < c.h) {
                path.push_back(c);
                fill(f.nodes[n].first + k, lo, hi);
                path.pop_back();
                return;
            }
        }
    }
};

Bytes decodeVolume(const File& f) {
    const uint64_t voxels = uint64_t(f.w) * f.h * f.d;
    if (voxels * f.typeBytes > (uint64_t(1) << 32)) reject(kLimitExceeded, "volume larger than 4 GiB");
    Bytes out(size_t(voxels * f.typeBytes));
    ColumnDecoder col{f, 0, 0, std::vector<uint32_t>(f.d), {}};
    for (uint32_t y = 0; y < f.h; ++y)
        for (uint32_t x = 0; x < f.w; ++x) {
            col.x = x;
            col.y = y;
            col.path = {Rect{0, 0, f.w, f.h}};
            col.fill(0, 0, f.d);
            for (uint32_t z = 0; z < f.d; ++z) {
                const uint64_t i = (uint64_t(z) * f.h + y) * f.w + x;
                for (uint32_t k = 0; k < f.typeBytes; ++k) out[size_t(i * f.typeBytes + k)] = uint8_t(col.values[z] >> (8 * k));
            }
        }
    return out;
}

// The values of column (x, y), bottom-up, by the column algorithm of §9.2: for volumes
// too large to decode whole (the plane of width 2^32 - 1 of the sampled vectors).
std::vector<uint32_t> decodeColumn(const File& f, uint32_t x, uint32_t y) {
    if (x >= f.w || y >= f.h) reject(kLimitExceeded, "column outside the volume");
    ColumnDecoder col{f, x, y, std::vector<uint32_t>(f.d), {}};
    col.path = {Rect{0, 0, f.w, f.h}};
    col.fill(0, 0, f.d);
    return col.values;
}

}  // namespace

int main(int argc, char** argv) {
    // qs_ref_decode FILE.qs --column X Y [--column X Y ...]: the load checks, then only
    // the named columns (no full decode, no full validation), one line each:
    // "column X Y: v0 v1 ... v(d-1)".
    uint32_t variable = 0;
    if (argc >= 4 && std::string(argv[2]) == "--var") {
        variable = uint32_t(std::stoul(argv[3]));
        for (int i = 2; i + 2 < argc; ++i) argv[i] = argv[i + 2];
        argc -= 2;
    }
    std::vector<std::pair<uint32_t, uint32_t>> columns;
    if (argc >= 5 && std::string(argv[2]) == "--column") {
        for (int i = 2; i < argc; i += 3) {
            if (i + 2 >= argc || std::string(argv[i]) != "--column") {
                std::cerr << "usage: qs_ref_decode FILE.qs --column X Y [--column X Y ...]\n";
                return 2;
            }
            columns.emplace_back(uint32_t(std::stoul(argv[i + 1])), uint32_t(std::stoul(argv[i + 2])));
        }
    } else if (argc < 2 || argc > 3 || argv[1][0] == '-') {
        std::cerr << "usage: qs_ref_decode FILE.qs [OUT.raw] | FILE.qs --column X Y [--column X Y ...]\n";
        return 2;
    }
    File f;
    {
        std::ifstream in(argv[1], std::ios::binary);
        if (!in) {
            std::cerr << "cannot open " << argv[1] << "\n";
            return 2;
        }
        f.bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    try {
        readContainer(f);
        // Steps 10-12 for each variable's tree in turn, then GEOR (§11.1, §15.2).
        const uint32_t trees = uint32_t(std::max<size_t>(1, f.vars.size()));
        if (variable >= trees) {
            std::cerr << "the file has " << trees << " variable(s), no variable " << variable << "\n";
            return 2;
        }
        for (uint32_t k = 0; k < trees; ++k) {
            loadTree(f, k);
            checkStructure(f);
            if (const File::Section* m = f.find(id("MIPS"))) checkMipmaps(f, *m);
            checkOptional(f);
        }
        checkGeor(f);
        if (f.features & kFeatureBricks) {  // §15.3: declared, so some tree has bricks
            bool any = false;
            for (const File::Section& sec : f.sections) any |= sec.id == id("BDIR");
            if (!any) reject(kCorrupt, "FEAT Brick_Intervals without BDIR and BDAT");
        }
        // Full validation of every tree (decoding checks the invariant), the chosen one last.
        Bytes volume;
        for (uint32_t k = 0; k < trees && columns.empty(); ++k) {
            if (k == variable) continue;
            loadTree(f, k);
            checkStructure(f);
            decodeVolume(f);
            checkBrickVoxels(f);
            if (const File::Section* m = f.find(id("MIPS"))) checkMipmapValues(f, *m, checkMipmaps(f, *m));
        }
        loadTree(f, variable);
        checkStructure(f);
        const File::Section* mipsSection = f.find(id("MIPS"));
        std::vector<MipRecord> mips;
        if (mipsSection) mips = checkMipmaps(f, *mipsSection);
        if (!columns.empty()) {
            for (auto [x, y] : columns) {
                std::cout << "column " << x << " " << y << ":";
                for (uint32_t v : decodeColumn(f, x, y)) std::cout << " " << v;
                std::cout << "\n";
            }
            return 0;
        }
        volume = decodeVolume(f);
        checkBrickVoxels(f);
        if (mipsSection) checkMipmapValues(f, *mipsSection, mips);
        if (argc == 3) {
            std::ofstream out(argv[2], std::ios::binary);
            out.write(reinterpret_cast<const char*>(volume.data()), std::streamsize(volume.size()));
            if (!out) {
                std::cerr << "cannot write " << argv[2] << "\n";
                return 2;
            }
        }
        std::cout << "ok " << f.w << "x" << f.h << "x" << f.d << " u" << 8 * f.typeBytes;
        if (!f.vars.empty()) std::cout << " variable " << variable << " '" << f.vars[variable].name << "' of " << trees;
        std::cout << "\n";
        return 0;
    } catch (const Reject& r) {
        std::cerr << "error " << r.code << " " << codeName(r.code) << ": " << r.message << "\n";
        return 1;
    }
}
