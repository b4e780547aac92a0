// Min–max mipmaps of the heightfields (paper §6.2; format-spec/mipmaps.md).
//
// Level l of a w × h heightfield has ceil(w / 2^l) × ceil(h / 2^l) texels; texel (i, j)
// covers columns [i·2^l, (i+1)·2^l) × [j·2^l, (j+1)·2^l) clipped to the domain, so level
// l + 1 is the 2 × 2 reduction of level l (footprints nest for any w and h). Values are
// stored relative to the heightfield's minimum in the narrowest of 8, 16 and 32 bits.
#include "qs/mipmap.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "qs/detail/parallel.h"
#include "qs/inspect.h"

namespace qs {

namespace {

using layout::Rect;

uint32_t shiftCeil(uint32_t n, uint32_t l) { return uint32_t((uint64_t(n) + (uint64_t(1) << l) - 1) >> l); }

// Level of the 1 × 1 texel: ceil(log2(max(w, h))).
uint32_t topLevel(uint32_t w, uint32_t h) {
    uint32_t l = 0;
    while (shiftCeil(w, l) > 1 || shiftCeil(h, l) > 1) ++l;
    return l;
}

uint32_t valueBytesFor(uint32_t range) { return range <= 0xFFu ? 1 : range <= 0xFFFFu ? 2 : 4; }

uint64_t levelWords(uint64_t texels, uint32_t valueBytes) { return (texels * 2 * valueBytes + 3) / 4; }

Status corrupt(const std::string& what) { return {ErrorCode::kCorrupt, "section MIPS: " + what}; }

// Appends texel t = (mn, mx), already relative to the base, to a level's words.
void putTexel(std::vector<uint32_t>& words, uint64_t at, uint64_t t, uint32_t valueBytes, uint32_t mn, uint32_t mx) {
    switch (valueBytes) {
        case 1: words[at + t / 2] |= (mn | mx << 8) << (16 * (t % 2)); break;
        case 2: words[at + t] = mn | mx << 16; break;
        default:
            words[at + 2 * t] = mn;
            words[at + 2 * t + 1] = mx;
    }
}


// The levels of one heightfield (decoded heights, w × h), as the words that follow its
// level table, with the table's offsets relative to the start of the table.
struct RecordMips {
    uint32_t levels = 0, first = 0, valueBytes = 0, base = 0;
    std::vector<uint32_t> words;  // level table (levels words) then the levels
};

RecordMips buildRecord(const std::vector<uint32_t>& hf, uint32_t w, uint32_t h, uint32_t firstLevel) {
    RecordMips r;
    const uint32_t top = topLevel(w, h);
    r.first = std::min(firstLevel, top);
    r.levels = top - r.first + 1;
    const auto [mnIt, mxIt] = std::minmax_element(hf.begin(), hf.end());
    r.base = *mnIt;
    r.valueBytes = valueBytesFor(*mxIt - *mnIt);
    r.words.assign(r.levels, 0);
    // Level `first` from the heights, then each level from the previous one.
    std::vector<MinMax> cur, next;
    uint32_t cw = shiftCeil(w, r.first), ch = shiftCeil(h, r.first);
    cur.assign(size_t(cw) * ch, MinMax{UINT32_MAX, 0});
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            MinMax& t = cur[size_t(y >> r.first) * cw + (x >> r.first)];
            const uint32_t v = hf[size_t(y) * w + x] - r.base;
            t.min = std::min(t.min, v);
            t.max = std::max(t.max, v);
        }
    for (uint32_t k = 0;; ++k) {
        const uint64_t at = r.words.size();
        r.words[k] = uint32_t(at);
        r.words.resize(at + levelWords(cur.size(), r.valueBytes), 0);
        for (uint64_t t = 0; t < cur.size(); ++t) putTexel(r.words, at, t, r.valueBytes, cur[t].min, cur[t].max);
        if (k + 1 == r.levels) break;
        const uint32_t nw = shiftCeil(cw, 1), nh = shiftCeil(ch, 1);  // ceil(n / 2) in 64 bits
        next.assign(size_t(nw) * nh, MinMax{UINT32_MAX, 0});
        for (uint32_t j = 0; j < ch; ++j)
            for (uint32_t i = 0; i < cw; ++i) {
                MinMax& t = next[size_t(j / 2) * nw + i / 2];
                const MinMax& s = cur[size_t(j) * cw + i];
                t.min = std::min(t.min, s.min);
                t.max = std::max(t.max, s.max);
            }
        cur.swap(next);
        cw = nw, ch = nh;
    }
    return r;
}

Expected<std::vector<uint32_t>> decodeDomain(const QuadStack& q, uint64_t i, const Rect& r) {
    const auto& s = q.sections();
    const auto& rec = s.heightfields[i];
    std::vector<uint32_t> hf(size_t(r.area()));
    Status st = decodeHeightfield(rec, s.heightfieldData.data() + rec.offset, s.heightfields[i + 1].offset - rec.offset,
                                  r.w, r.h, hf);
    if (!st) return st.withContext("heightfield " + std::to_string(i) + ": ");
    return hf;
}

bool hasLevels(const QuadStack& q, uint64_t i, const Rect& domain) {
    return domain.w && q.sections().heightfields[i].codec != uint8_t(layout::HfCodec::kConstant);
}

}  // namespace

Expected<std::vector<uint8_t>> buildMipmaps(const QuadStack& q, const MipmapOptions& options) {
    if (options.firstLevel > 32) return Status(ErrorCode::kInvalidArgument, "mipmap first level must be at most 32");
    const uint64_t n = q.heightfieldCount();
    const auto domains = heightfieldDomains(q);
    std::vector<RecordMips> parts(n);
    std::vector<Status> errors(n);
    try {
        detail::parallelFor(n, options.threads, [&](uint64_t i) {
            if (!hasLevels(q, i, domains[i])) return;
            auto hf = decodeDomain(q, i, domains[i]);
            if (!hf) {
                errors[i] = hf.status();
                return;
            }
            parts[i] = buildRecord(*hf, domains[i].w, domains[i].h, options.firstLevel);
        });
        for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
        uint64_t total = kMipmapHeaderWords + n * kMipmapEntryWords;
        for (const auto& p : parts) total += p.words.size();
        if (total >= (uint64_t(1) << 32))
            return Status(ErrorCode::kLimitExceeded, "mipmaps of " + std::to_string(total) + " words exceed 2^32 words");
        std::vector<uint32_t> words;
        words.reserve(size_t(total));
        words.insert(words.end(), {kMipmapVersion, uint32_t(n), 0u, 0u});
        uint64_t cursor = kMipmapHeaderWords + n * kMipmapEntryWords;
        for (const auto& p : parts) {
            if (p.levels == 0) {
                words.insert(words.end(), {0u, 0u, 0u, 0u});
                continue;
            }
            words.insert(words.end(), {uint32_t(cursor), p.levels | p.first << 8 | p.valueBytes << 16, p.base, 0u});
            cursor += p.words.size();
        }
        for (auto& p : parts) {
            const uint64_t start = words.size();
            for (uint32_t k = 0; k < p.levels; ++k) p.words[k] += uint32_t(start);  // table: absolute offsets
            words.insert(words.end(), p.words.begin(), p.words.end());
            p = RecordMips();
        }
        std::vector<uint8_t> bytes(words.size() * 4);
        std::memcpy(bytes.data(), words.data(), bytes.size());
        return bytes;
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "out of memory while building mipmaps");
    }
}

Status ensureMipmaps(QuadStack& q, const MipmapOptions& options) {
    if (!q.sections().mipmaps.empty()) return Status::ok();
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, buildMipmaps(q, options));
    q.setMipmaps(std::move(bytes));
    return Status::ok();
}

uint32_t MipmapView::word(uint64_t i) const {
    uint32_t v;
    std::memcpy(&v, mBytes.data() + 4 * i, 4);
    return v;
}

Expected<MipmapView> MipmapView::open(const QuadStack& q) {
    MipmapView m;
    m.mBytes = q.sections().mipmaps;
    if (m.mBytes.empty()) return Status(ErrorCode::kNotFound, "the QuadStack has no MIPS section");
    const uint64_t size = m.mBytes.size();
    if (size % 4) return corrupt("size " + std::to_string(size) + " is not a multiple of 4");
    const uint64_t nWords = size / 4;
    if (nWords < kMipmapHeaderWords) return corrupt("size " + std::to_string(size) + " is shorter than the 4-word header");
    if (m.word(0) != kMipmapVersion)
        return {ErrorCode::kCorrupt, "section MIPS: Mips_Version is " + std::to_string(m.word(0)) + ", expected 1"};
    const uint64_t n = q.heightfieldCount();
    if (m.word(1) != n)
        return corrupt("Record_Count is " + std::to_string(m.word(1)) + ", the directory has " + std::to_string(n));
    if (m.word(2) || m.word(3)) return corrupt("reserved header words are not zero");
    if (kMipmapHeaderWords + n * kMipmapEntryWords > nWords)
        return corrupt("the directory of " + std::to_string(n) + " entries does not fit in " + std::to_string(size) +
                       " bytes");
    const auto domains = heightfieldDomains(q);
    m.mDims.resize(n);
    uint64_t cursor = kMipmapHeaderWords + n * kMipmapEntryWords;
    for (uint64_t i = 0; i < n; ++i) {
        const std::string at = "entry " + std::to_string(i) + ": ";
        const uint32_t offset = m.entry(uint32_t(i), 0), info = m.entry(uint32_t(i), 1);
        const uint32_t levels = info & 0xFFu, first = (info >> 8) & 0xFFu, valueBytes = (info >> 16) & 0xFFu;
        if (m.entry(uint32_t(i), 3) || (info >> 24)) return corrupt(at + "reserved bits are not zero");
        m.mDims[i] = {domains[i].w, domains[i].h};
        if (!hasLevels(q, i, domains[i])) {
            if (offset || info || m.entry(uint32_t(i), 2))
                return corrupt(at + "a constant or unreferenced heightfield must have an all-zero entry");
            continue;
        }
        const uint32_t top = topLevel(domains[i].w, domains[i].h);
        if (first > top || levels != top - first + 1)
            return corrupt(at + std::to_string(levels) + " levels from level " + std::to_string(first) + ", a " +
                           std::to_string(domains[i].w) + "x" + std::to_string(domains[i].h) +
                           " heightfield needs levels up to " + std::to_string(top));
        if (valueBytes != 1 && valueBytes != 2 && valueBytes != 4)
            return corrupt(at + "Value_Bytes is " + std::to_string(valueBytes) + " (1, 2 or 4)");
        if (offset != cursor)
            return corrupt(at + "Data_Offset is " + std::to_string(offset) + ", expected " + std::to_string(cursor));
        if (cursor + levels > nWords) return corrupt(at + "level table past the end");
        uint64_t levelAt = cursor + levels;
        for (uint32_t k = 0; k < levels; ++k) {
            if (m.word(cursor + k) != levelAt)
                return corrupt(at + "level " + std::to_string(k) + " offset is " + std::to_string(m.word(cursor + k)) +
                               ", expected " + std::to_string(levelAt));
            const uint32_t l = first + k;
            const uint64_t texels = uint64_t(shiftCeil(domains[i].w, l)) * shiftCeil(domains[i].h, l);
            levelAt += levelWords(texels, valueBytes);
            if (levelAt > nWords)
                return corrupt(at + "level " + std::to_string(k) + " past the end");
            if (valueBytes == 1 && texels % 2 && (m.word(levelAt - 1) >> 16))
                return corrupt(at + "padding after level " + std::to_string(k) + " is not zero");
        }
        cursor = levelAt;
    }
    if (cursor != nWords)
        return corrupt("section is " + std::to_string(size) + " bytes, its layout needs " + std::to_string(cursor * 4));
    return m;
}

MipmapView::Level MipmapView::level(uint32_t record, uint32_t k) const {
    const uint32_t l = firstLevel(record) + k;
    return {l, shiftCeil(mDims[record].first, l), shiftCeil(mDims[record].second, l)};
}

MinMax MipmapView::texel(uint32_t record, uint32_t k, uint32_t tx, uint32_t ty) const {
    const uint32_t info = entry(record, 1);
    const uint32_t valueBytes = (info >> 16) & 0xFFu, base = entry(record, 2);
    const Level lv = level(record, k);
    const uint64_t at = word(uint64_t(entry(record, 0)) + k);
    MinMax v = mipmapTexel(mBytes.data(), at, uint64_t(ty) * lv.width + tx, valueBytes);
    return {v.min + base, v.max + base};
}

Status verifyMipmaps(const QuadStack& q) {
    QS_ASSIGN_OR_RETURN(MipmapView m, MipmapView::open(q));
    const auto domains = heightfieldDomains(q);
    for (uint32_t i = 0; i < m.recordCount(); ++i) {
        if (!m.levelCount(i)) continue;
        QS_ASSIGN_OR_RETURN(std::vector<uint32_t> hf, decodeDomain(q, i, domains[i]));
        const RecordMips want = buildRecord(hf, domains[i].w, domains[i].h, m.firstLevel(i));
        const uint32_t storedBase = m.entry(i, 2), valueBytes = (m.entry(i, 1) >> 16) & 0xFFu;
        for (uint32_t k = 0; k < m.levelCount(i); ++k) {
            const MipmapView::Level lv = m.level(i, k);
            const uint64_t at = m.word(uint64_t(m.entry(i, 0)) + k);
            for (uint32_t ty = 0; ty < lv.height; ++ty)
                for (uint32_t tx = 0; tx < lv.width; ++tx) {
                    const uint64_t t = uint64_t(ty) * lv.width + tx;
                    MinMax w = mipmapTexel(reinterpret_cast<const uint8_t*>(want.words.data()), want.words[k], t, want.valueBytes);
                    // The stored bounds, exactly (Min + Value_Base may exceed 32 bits in a damaged file).
                    const MinMax raw = mipmapTexel(m.mBytes.data(), at, t, valueBytes);
                    const uint64_t gotMin = uint64_t(raw.min) + storedBase, gotMax = uint64_t(raw.max) + storedBase;
                    const uint64_t wantMin = uint64_t(w.min) + want.base, wantMax = uint64_t(w.max) + want.base;
                    if (gotMin == wantMin && gotMax == wantMax) continue;
                    const uint32_t s = lv.log2Footprint;
                    const uint64_t x0 = uint64_t(tx) << s, y0 = uint64_t(ty) << s;
                    const uint64_t x1 = std::min<uint64_t>(x0 + (uint64_t(1) << s), domains[i].w);
                    const uint64_t y1 = std::min<uint64_t>(y0 + (uint64_t(1) << s), domains[i].h);
                    return {ErrorCode::kInvariantViolation,
                            "section MIPS: heightfield " + std::to_string(i) + " level " + std::to_string(s) +
                                " texel (" + std::to_string(tx) + ", " + std::to_string(ty) + ") holds [" +
                                std::to_string(gotMin) + ", " + std::to_string(gotMax) + "]" +
                                (gotMin > gotMax ? " (Min > Max)" : "") + ", but the heights of its footprint [" +
                                std::to_string(x0) + ", " + std::to_string(x1) + ") x [" + std::to_string(y0) + ", " +
                                std::to_string(y1) + ") lie in [" + std::to_string(wantMin) + ", " +
                                std::to_string(wantMax) + "]"};
                }
        }
    }
    return Status::ok();
}

}  // namespace qs
