// QuadStack — min–max mipmaps of the heightfields (paper §6.2, after Tevs et al. 2008):
// the optional MIPS section (format-spec/mipmaps.md).
//
// For every heightfield record, levels l = First_Level .. L of per-texel (min, max) of the
// heights, where texel (i, j) of level l covers the columns
// [i·2^l, min((i+1)·2^l, w)) × [j·2^l, min((j+1)·2^l, h)) of the heightfield's domain
// (any w × h, not only powers of two) and level L is 1 × 1. Level 0 would be the
// heightfield itself, which a ray caster reads through heightfieldSample(). The section
// is a flat array of little-endian u32 words, used in place by the CPU ray caster and
// uploaded unchanged as a std430 uint[] buffer:
//
//   | header 4 words | directory: 4 words per record | per record: level table, levels |
//
// A file without the section is complete; ensureMipmaps() builds it after loading.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs {

inline constexpr uint32_t kMipmapVersion = 1;
inline constexpr uint32_t kMipmapHeaderWords = 4;
inline constexpr uint32_t kMipmapEntryWords = 4;

struct MipmapOptions {
    // log2 of the footprint of the finest stored level (0: the heights themselves, 1: 2×2,
    // 2: 4×4, ...). Finer levels skip more of a ray's heightfield tests and cost more:
    // about (4/3) / 4^firstLevel texels per height. The default, 16×16 footprints, keeps
    // the section at a few percent of a layered file; the ray casters' frame times were the
    // same within noise at 4×4 (bench/README.md, "Mipmap first level").
    uint32_t firstLevel = 4;
    unsigned threads = 0;  // 0: all cores
};

// The bytes of the MIPS section of q. Fails when a heightfield does not decode (q should
// have passed validateStructure) or when the section would exceed 2^32 words.
Expected<std::vector<uint8_t>> buildMipmaps(const QuadStack& q, const MipmapOptions& options = {});

// Attaches mipmaps to q when it has none (e.g. after reading a file written without them).
Status ensureMipmaps(QuadStack& q, const MipmapOptions& options = {});

struct MinMax {
    uint32_t min = 0, max = 0;
    bool operator==(const MinMax&) const = default;
};

// Texel t (row-major) of a level whose values start at word `at` of `bytes`, values of
// `valueBytes` (1: min and max in a half word, two texels a word; 2: in a word; 4: two
// words), without the record's base: the layout of format-spec/mipmaps.md, also used by
// the point query's own tiles of bounds.
inline MinMax mipmapTexel(const uint8_t* bytes, uint64_t at, uint64_t t, uint32_t valueBytes) {
    auto word = [&](uint64_t i) {
        uint32_t v;
        std::memcpy(&v, bytes + 4 * i, 4);
        return v;
    };
    switch (valueBytes) {
        case 1: {
            const uint32_t half = word(at + t / 2) >> (16 * (t % 2));
            return {half & 0xFFu, (half >> 8) & 0xFFu};
        }
        case 2: {
            const uint32_t v = word(at + t);
            return {v & 0xFFFFu, v >> 16};
        }
        default: return {word(at + 2 * t), word(at + 2 * t + 1)};
    }
}

// Read access to a validated MIPS section. Holds a view of q's section: q must outlive it.
class MipmapView {
public:
    struct Level {
        uint32_t log2Footprint = 0;  // texels cover 2^log2Footprint × 2^log2Footprint columns
        uint32_t width = 0, height = 0;
    };

    // Validates q's MIPS section against q's heightfields (directory size, per record the
    // level count for its domain, value format, offsets, exact section size, reserved
    // words zero) so that every accessor below reads inside it: format-spec/mipmaps.md
    // "Validation", O(records × levels), texel values unread. kCorrupt naming the entry and
    // field on a violation, kNotFound without a section. The .qs reader runs it at load.
    static Expected<MipmapView> open(const QuadStack& q);

    uint32_t recordCount() const { return uint32_t(mDims.size()); }
    // 0 for a constant or unreferenced heightfield (no levels stored).
    uint32_t levelCount(uint32_t record) const { return entry(record, 1) & 0xFFu; }
    uint32_t firstLevel(uint32_t record) const { return (entry(record, 1) >> 8) & 0xFFu; }
    // Precondition: k < levelCount(record).
    Level level(uint32_t record, uint32_t k) const;
    // Precondition: k < levelCount(record), tx < level(record, k).width, ty < ... height.
    MinMax texel(uint32_t record, uint32_t k, uint32_t tx, uint32_t ty) const;
    // Where level k's texels start (a word index into bytes()), the bytes of one texel value
    // (1, 2 or 4) and the base added to each value: what a reader needs to read texels
    // itself (the point query's texel hints). Precondition: k < levelCount(record).
    uint64_t levelWord(uint32_t record, uint32_t k) const { return word(uint64_t(entry(record, 0)) + k); }
    uint32_t valueBytes(uint32_t record) const { return (entry(record, 1) >> 16) & 0xFFu; }
    uint32_t valueBase(uint32_t record) const { return entry(record, 2); }
    std::span<const uint8_t> bytes() const { return mBytes; }

private:
    friend Status verifyMipmaps(const QuadStack& q);
    uint32_t word(uint64_t i) const;
    uint32_t entry(uint32_t record, uint32_t field) const {
        return word(kMipmapHeaderWords + uint64_t(record) * kMipmapEntryWords + field);
    }
    std::span<const uint8_t> mBytes;
    std::vector<std::pair<uint32_t, uint32_t>> mDims;  // domain w, h per record
};

// Full validation of q's MIPS section: open() and then every texel equals the min and
// max over its footprint of the decoded heightfield (O(samples × levels)). A wrong texel
// (including Min > Max) is kInvariantViolation naming the heightfield, level, texel, its
// footprint's columns, the stored and the true bounds; kNotFound without a section. Run
// by readFile/readMemory with ReadOptions::checkInvariant and by `qs validate`.
Status verifyMipmaps(const QuadStack& q);

}  // namespace qs
