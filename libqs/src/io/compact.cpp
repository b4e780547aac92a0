// Compact storage (format 1.1, spec §15.4 and §15.5): what a file holds where it is written
// for size rather than for mapping, and how a reader turns it back into the arrays that
// queries, the ray casters and the GPU use.
//
// - Codec 6 (feature Codec_6): a heightfield's MED prediction residuals as bytes, decoded
//   whole. It has no random access; a reader transcodes every codec 6 record at load into
//   the codec the builder would choose (qs::encodeHeightfield under `auto`), so that in
//   memory the heightfields keep their two-to-four-read samples.
// - Compressed sections (feature Compressed_Sections, Section_Flags bit 1): a section
//   stored as a raw LZMA2 stream (liblzma), decompressed at load. Residual bytes are what
//   LZMA2 codes well: its literal coder conditions on the previous byte, its matches find
//   the rows and fields that repeat (docs/ARCHITECTURE.md §12 measures both).
//
// The in-memory QuadStack never holds codec 6 or compressed bytes: what is written
// compactly loads into the same kind of QuadStack as a mapped file.
#include <lzma.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <numeric>
#include <string>

#include "container.h"
#include "qs/codec.h"
#include "qs/detail/brick_codec.h"
#include "qs/detail/parallel.h"
#include "qs/inspect.h"

namespace qs::io_detail {

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

constexpr uint8_t kCodec6Run = 254, kCodec6Escape = 255;

int64_t med(int64_t a, int64_t b, int64_t c) {
    if (c >= std::max(a, b)) return std::min(a, b);
    if (c <= std::min(a, b)) return std::max(a, b);
    return a + b - c;
}

// The prediction of sample (x, y) from the samples before it in raster order (spec §15.4).
inline int64_t predict(const int64_t* d, uint32_t w, uint32_t x, uint32_t y) {
    if (y == 0) return x ? d[x - 1] : 0;
    const int64_t* row = d + size_t(y) * w;
    if (x == 0) return row[-int64_t(w)];
    return med(row[x - 1], row[x - int64_t(w)], row[x - 1 - int64_t(w)]);
}

void put32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

uint32_t get32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

}  // namespace

void encodeCodec6(std::span<const uint32_t> heights, uint32_t w, uint32_t h, layout::HeightfieldRecord& rec,
                  std::vector<uint8_t>& out) {
    const auto [mnIt, mxIt] = std::minmax_element(heights.begin(), heights.end());
    const uint32_t base = *mnIt;
    std::vector<int64_t> d(heights.size());
    for (size_t i = 0; i < d.size(); ++i) d[i] = int64_t(heights[i]) - base;
    const uint8_t depth = rec.depth;
    rec = {};
    rec.codec = kCodec6;
    rec.depth = depth;
    rec.base = base;
    rec.offset = out.size();
    put32(out, w);
    put32(out, h);
    put32(out, *mxIt - base);
    // Zigzag residuals in raster order, then codes: runs of zeros, small values, escapes.
    std::vector<uint64_t> z(d.size());
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const int64_t e = d[size_t(y) * w + x] - predict(d.data(), w, x, y);
            z[size_t(y) * w + x] = e >= 0 ? uint64_t(e) * 2 : uint64_t(-e) * 2 - 1;
        }
    for (size_t i = 0; i < z.size();) {
        if (z[i] == 0 && i + 1 < z.size() && z[i + 1] == 0) {
            size_t j = i;
            while (j < z.size() && z[j] == 0) ++j;
            out.push_back(kCodec6Run);
            for (uint64_t n = j - i - 2;; n >>= 7) {  // LEB128
                out.push_back(uint8_t(n & 127) | (n >= 128 ? 128 : 0));
                if (n < 128) break;
            }
            i = j;
        } else if (z[i] < kCodec6Run) {
            out.push_back(uint8_t(z[i++]));
        } else {
            out.push_back(kCodec6Escape);
            for (int b = 0; b < 8; ++b) out.push_back(uint8_t(z[i] >> (8 * b)));
            ++i;
        }
    }
    out.resize((out.size() + 3) / 4 * 4, 0);
}

Status decodeCodec6(const layout::HeightfieldRecord& rec, std::span<const uint8_t> payload, const Dims& plane,
                    uint32_t& w, uint32_t& h, std::vector<uint32_t>& heights) {
    auto bad = [](const std::string& m) { return Status(ErrorCode::kCorrupt, m); };
    if (rec.param != 0) return bad("Param is " + num(rec.param) + " (expected 0)");
    if (payload.size() < 12 || payload.size() % 4)
        return bad("payload of " + num(payload.size()) + " bytes (expected a multiple of 4, at least 12)");
    w = get32(payload.data());
    h = get32(payload.data() + 4);
    const uint32_t range = get32(payload.data() + 8);
    if (w == 0 || h == 0) return bad("Width x Height " + num(w) + "x" + num(h) + " has a zero extent");
    if (uint64_t(rec.base) + range > UINT32_MAX)
        return bad("Base " + num(rec.base) + " + Range " + num(range) + " exceeds 2^32 - 1");
    const uint64_t n = uint64_t(w) * h;
    // A zero run codes any number of samples in a few bytes: the domain is bounded by the
    // volume's plane (the reader's column limit) before anything is allocated.
    if (w > plane.w || h > plane.h)
        return bad("Width x Height " + num(w) + "x" + num(h) + " exceeds the volume's plane " + num(plane.w) + "x" +
                   num(plane.h));
    std::vector<int64_t> d(static_cast<size_t>(n));
    size_t pos = 12;
    const uint8_t* p = payload.data();
    uint64_t zeros = 0;  // samples of the current run still to place
    for (uint64_t i = 0; i < n; ++i) {
        const uint32_t x = uint32_t(i % w), y = uint32_t(i / w);
        const size_t at = pos;
        uint64_t z = 0;
        if (zeros) {
            --zeros;
        } else {
            if (pos >= payload.size())
                return bad("codes end at byte " + num(at) + " before sample (" + num(x) + ", " + num(y) + ")");
            z = p[pos++];
            if (z == kCodec6Run) {
                uint64_t run = 0;
                for (int shift = 0;; shift += 7) {
                    if (pos >= payload.size()) return bad("zero run at byte " + num(at) + " runs past the payload");
                    if (shift > 63) return bad("zero run length at byte " + num(at) + " is longer than 10 bytes");
                    const uint8_t b = p[pos++];
                    run |= uint64_t(b & 127) << shift;
                    if (!(b & 128)) {
                        if (b == 0 && shift) return bad("zero run length at byte " + num(at) + " is not minimal");
                        break;
                    }
                }
                if (n - i < 2 || run > n - i - 2)
                    return bad("zero run of " + num(run) + " + 2 samples at byte " + num(at) + " passes the field's end");
                zeros = run + 1;
                z = 0;
            } else if (z == kCodec6Escape) {
                if (payload.size() - pos < 8) return bad("escaped residual at byte " + num(at) + " runs past the payload");
                std::memcpy(&z, p + pos, 8);
                pos += 8;
                if (z < kCodec6Run) return bad("escaped residual " + num(z) + " at byte " + num(at) + " is below 254");
                if (z > 2 * uint64_t(UINT32_MAX))
                    return bad("residual " + num(z) + " at byte " + num(at) + " exceeds 2^33 - 2");
            }
        }
        const int64_t e = z & 1 ? -int64_t((z + 1) / 2) : int64_t(z / 2);
        const int64_t v = predict(d.data(), w, x, y) + e;
        if (v < 0 || v > int64_t(range))
            return bad("sample (" + num(x) + ", " + num(y) + ") decodes to Base + " + std::to_string(v) +
                       ", outside [Base, Base + Range " + num(range) + "] (code at byte " + num(at) + ")");
        d[size_t(i)] = v;
    }
    if (payload.size() - pos >= 4)
        return bad(num(payload.size() - pos) + " bytes after the last residual (at most 3 bytes of padding)");
    for (size_t i = pos; i < payload.size(); ++i)
        if (p[i]) return bad("padding byte " + num(i) + " is not zero");
    heights.resize(size_t(n));
    for (size_t i = 0; i < heights.size(); ++i) heights[i] = uint32_t(d[i] + rec.base);
    return Status::ok();
}

Status storeCodec6(const QuadStack& q, unsigned threads, std::vector<uint8_t>& hdir, std::vector<uint8_t>& hdat,
                   bool& any) {
    const QuadStackSections& s = q.sections();
    const std::vector<layout::Rect> domains = heightfieldDomains(q);
    const size_t n = s.heightfields.size() - 1;
    std::vector<layout::HeightfieldRecord> recs(s.heightfields.begin(), s.heightfields.end());
    std::vector<std::vector<uint8_t>> payloads(n);
    std::vector<Status> errors(n);
    detail::parallelFor(n, threads, [&](uint64_t i) {
        const layout::HeightfieldRecord& r = s.heightfields[i];
        const uint64_t size = s.heightfields[i + 1].offset - r.offset;
        const uint8_t* payload = s.heightfieldData.data() + r.offset;
        const layout::Rect& d = domains[i];
        if (r.codec == uint8_t(layout::HfCodec::kConstant) || !d.w) {
            payloads[i].assign(payload, payload + size);
            return;
        }
        std::vector<uint32_t> heights(size_t(d.area()));
        if (Status st = decodeHeightfield(r, payload, size, d.w, d.h, heights); !st) {
            errors[i] = st.withContext("heightfield " + num(i) + ": ");
            return;
        }
        layout::HeightfieldRecord out = r;
        encodeCodec6(heights, d.w, d.h, out, payloads[i]);
        recs[i] = out;
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    any = false;
    hdat.clear();
    for (size_t i = 0; i < n; ++i) {
        any |= recs[i].codec == kCodec6;
        recs[i].offset = hdat.size();
        hdat.insert(hdat.end(), payloads[i].begin(), payloads[i].end());
    }
    recs[n].offset = hdat.size();
    hdir.resize(recs.size() * sizeof(layout::HeightfieldRecord));
    std::memcpy(hdir.data(), recs.data(), hdir.size());
    return Status::ok();
}

Status transcodeCodec6(QuadStackSections& sec, std::shared_ptr<const void>& backing, uint64_t hdirOffset,
                       const Dims& dims, std::vector<StatedDomain>& stated) {
    struct Owned {
        std::shared_ptr<const void> previous;
        std::vector<layout::HeightfieldRecord> directory;
        std::vector<uint64_t> data;  // 8-byte aligned payloads
    };
    const size_t n = sec.heightfields.size() - 1;
    auto owned = std::make_shared<Owned>();
    owned->directory.assign(sec.heightfields.begin(), sec.heightfields.end());
    std::vector<std::vector<uint8_t>> payloads(n);
    std::vector<Status> errors(n);
    std::vector<uint32_t> widths(n, 0), heights(n, 0);
    // Offsets were checked by the load steps before (ascending, inside HDAT).
    detail::parallelFor(n, 0, [&](uint64_t i) {
        const layout::HeightfieldRecord& r = sec.heightfields[i];
        const uint64_t size = sec.heightfields[i + 1].offset - r.offset;
        const uint8_t* payload = sec.heightfieldData.data() + r.offset;
        if (r.codec != kCodec6) {
            payloads[i].assign(payload, payload + size);
            return;
        }
        auto where = [&] {  // for messages only
            return "heightfield record " + num(i) + " at offset " + num(hdirOffset + 16 * i) +
                   " (codec 6, payload at byte " + num(r.offset) + " of HDAT): ";
        };
        std::vector<uint32_t> samples;
        uint32_t w = 0, h = 0;
        if (Status st = decodeCodec6(r, {payload, size_t(size)}, dims, w, h, samples); !st) {
            errors[i] = st.withContext(where());
            return;
        }
        widths[i] = w, heights[i] = h;
        layout::HeightfieldRecord out{};
        if (Status st = encodeHeightfield(samples, w, h, HfEncodeOptions{}, out, payloads[i]); !st) {
            errors[i] = st.withContext(where());
            return;
        }
        // Heights of a lossy build lie on a grid (multiples of a step, or the volume's
        // depth): the block codec's quantised codes, as the builder used them, where smaller.
        uint32_t step = 0;
        for (const uint32_t v : samples)
            if (v != dims.d) step = std::gcd(step, v);
        if (step > 1) {
            HfEncodeOptions q;
            q.quantStep = step;
            q.quantTop = dims.d;
            layout::HeightfieldRecord alt{};
            std::vector<uint8_t> altPayload;
            if (encodeHeightfield(samples, w, h, q, alt, altPayload) && altPayload.size() < payloads[i].size()) {
                out = alt;
                payloads[i].swap(altPayload);
            }
        }
        out.depth = r.depth;
        owned->directory[i] = out;
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    uint64_t total = 0;
    for (size_t i = 0; i < n; ++i) {
        owned->directory[i].offset = total;
        total += payloads[i].size();
        if (widths[i]) stated.push_back({uint32_t(i), widths[i], heights[i]});
    }
    owned->directory[n].offset = total;
    owned->data.assign(size_t((total + 7) / 8), 0);
    uint8_t* dst = reinterpret_cast<uint8_t*>(owned->data.data());
    for (size_t i = 0; i < n; ++i)
        if (!payloads[i].empty()) std::memcpy(dst + owned->directory[i].offset, payloads[i].data(), payloads[i].size());
    sec.heightfields = {owned->directory.data(), owned->directory.size()};
    sec.heightfieldData = {dst, size_t(total)};
    owned->previous = std::move(backing);
    backing = std::move(owned);
    return Status::ok();
}

// --- bricks in their storage form ----------------------------------------------------------

namespace {

namespace bk = detail::brick;

// The extent of every brick: the rectangle of the node whose interval names it × its depth
// (a tree that passed validateStructure, or one the builder made; a brick not named keeps
// zero dims).
std::vector<bk::BrickDims> brickDims(const QuadStack& q) {
    const QuadStackSections& s = q.sections();
    std::vector<bk::BrickDims> dims(size_t(q.brickCount()));
    const std::vector<layout::Rect> rects = q.nodeRects();
    for (uint64_t n = 0; n < q.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i) {
            const uint32_t attr = s.intervals[i].attr;
            if (!layout::isBrickAttr(attr) || attr - layout::kBrickAttr >= dims.size()) continue;
            const uint32_t b = attr - layout::kBrickAttr;
            dims[b] = {rects[n].w, rects[n].h, s.bricks[b].depth};
        }
    return dims;
}

// A brick's storage form is written where it is at most this many times the payload it
// replaces (a brick of few distinct blocks grows most), and a tree's storage forms only while they total at most kMaxStoredBytes: beyond
// that the compressor's time (about 2 MB/s at the default preset) is not what a default
// write should cost, and the block codes stay.
constexpr uint64_t kMaxStoredGrowth = 64, kMaxStoredBytes = uint64_t(1) << 30;

// Runs f(i) for every brick: few bricks (a volume that is one brick) one after the other,
// each with every worker (inner = true), else one worker each.
template <typename F>
void forEachBrick(size_t n, unsigned threads, F&& f) {
    if (n < 4)
        for (size_t i = 0; i < n; ++i) f(i, true);
    else
        detail::parallelFor(n, threads, [&](uint64_t i) { f(size_t(i), false); });
}

// The size of BDAT with brick i's payload replaced by replaced[i] where that is not empty.
uint64_t bricksSize(const QuadStackSections& s, const std::vector<std::vector<uint8_t>>& replaced) {
    uint64_t total = 0;
    for (size_t i = 0; i < replaced.size(); ++i)
        total += replaced[i].empty() ? s.bricks[i + 1].offset - s.bricks[i].offset : replaced[i].size();
    return total;
}

// That BDAT (each replacement freed once copied) and its directory.
void assembleBricks(const QuadStackSections& s, std::vector<std::vector<uint8_t>>& replaced,
                    std::vector<layout::BrickRecord>& recs, std::vector<uint8_t>& data) {
    const size_t n = replaced.size();
    recs.assign(s.bricks.begin(), s.bricks.end());
    data.clear();
    data.reserve(size_t(bricksSize(s, replaced)));
    for (size_t i = 0; i < n; ++i) {
        recs[i].offset = data.size();
        if (replaced[i].empty()) {
            const uint8_t* p = s.brickData.data() + s.bricks[i].offset;
            data.insert(data.end(), p, p + (s.bricks[i + 1].offset - s.bricks[i].offset));
        } else {
            data.insert(data.end(), replaced[i].begin(), replaced[i].end());
            std::vector<uint8_t>().swap(replaced[i]);
        }
    }
    recs[n].offset = data.size();
}

}  // namespace

Status storeBricks(const QuadStack& q, unsigned threads, std::vector<uint8_t>& bdir, std::vector<uint8_t>& bdat,
                   bool& any) {
    const QuadStackSections& s = q.sections();
    const std::vector<bk::BrickDims> dims = brickDims(q);
    const size_t n = dims.size();
    std::vector<std::vector<uint8_t>> stored(n);
    std::vector<Status> errors(n);
    forEachBrick(n, threads, [&](size_t i, bool) {
        const layout::BrickRecord& r = s.bricks[i];
        const uint8_t* payload = s.brickData.data() + r.offset;
        const uint64_t size = s.bricks[i + 1].offset - r.offset;
        if (!dims[i].w || bk::isStoredForm(payload)) return;
        const uint64_t voxels = uint64_t(dims[i].w) * dims[i].h * dims[i].d;
        if (voxels > kMaxStoredGrowth * size) return;  // a rough bound before the exact one
        const bk::BrickView view(payload, dims[i], q.type());
        if (Status st = bk::encodeStoredBrick(view, stored[i]); !st) errors[i] = st.withContext("brick " + num(i) + ": ");
        if (stored[i].size() > kMaxStoredGrowth * size) stored[i].clear();
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    any = std::any_of(stored.begin(), stored.end(), [](const std::vector<uint8_t>& p) { return !p.empty(); }) &&
          bricksSize(s, stored) <= kMaxStoredBytes;
    if (!any) return Status::ok();
    std::vector<layout::BrickRecord> recs;
    assembleBricks(s, stored, recs, bdat);
    bdir.resize(recs.size() * sizeof(layout::BrickRecord));
    std::memcpy(bdir.data(), recs.data(), bdir.size());
    return Status::ok();
}

Status transcodeStoredBricks(QuadStack& q, bool everyWholeByteBrick) try {
    const QuadStackSections& s = q.sections();
    const size_t n = size_t(q.brickCount());
    bool anyStored = false;
    for (size_t i = 0; i < n && !anyStored; ++i) anyStored = bk::isStoredForm(s.brickData.data() + s.bricks[i].offset);
    if (!anyStored) return Status::ok();
    const std::vector<bk::BrickDims> dims = brickDims(q);
    std::vector<std::vector<uint8_t>> payloads(n);
    std::vector<Status> errors(n);
    std::atomic<bool> changed{false};
    forEachBrick(n, 0, [&](size_t i, bool inner) {
        const uint8_t* payload = s.brickData.data() + s.bricks[i].offset;
        if (!bk::isStoredForm(payload)) return;
        const bk::BrickView view(payload, dims[i], q.type());
        if (!everyWholeByteBrick && uint32_t(std::bit_width(bk::largestValue(view))) == payload[10]) return;  // canonical
        if (Status st = bk::reencodeBrick(view, inner ? 0 : 1, payloads[i]); !st)
            errors[i] = st.withContext("brick " + num(i) + " (its storage form): ");
        changed = true;
    });
    for (const Status& e : errors) QS_RETURN_IF_ERROR(e);
    if (!changed) return Status::ok();
    std::vector<layout::BrickRecord> recs;
    std::vector<uint8_t> data;
    assembleBricks(s, payloads, recs, data);
    q.setBricks(std::move(recs), std::move(data));
    return Status::ok();
} catch (const std::bad_alloc&) {
    return Status(ErrorCode::kOutOfMemory, "out of memory while re-encoding bricks stored in their storage form");
}

// --- compressed sections ------------------------------------------------------------------

namespace {

constexpr uint32_t kCompressionLzma2 = 1;
constexpr uint64_t kDefaultPartBytes = uint64_t(16) << 20;
constexpr uint32_t kMinDictionary = 4096, kMaxDictionary = 1u << 26;

uint32_t dictionaryFor(uint64_t size, uint32_t presetDict) {
    uint64_t d = kMinDictionary;
    while (d < size && d < presetDict) d <<= 1;
    return uint32_t(std::min<uint64_t>(d, kMaxDictionary));
}

// Raw LZMA2 at `preset` with literal context lc, position bits pb; empty on failure.
// voxels: the input is a grid of whole-byte voxels (bricks in their storage form), whose
// matches are long: there the hash-chain match finder with a longer nice length is as
// small as the binary tree and a quarter faster (measured on the wing, magnetic and
// battery bricks).
std::vector<uint8_t> lzma2(std::span<const uint8_t> in, uint32_t preset, uint32_t lc, uint32_t pb, uint32_t& dict,
                           bool voxels = false) {
    lzma_options_lzma opt;
    if (lzma_lzma_preset(&opt, preset)) return {};
    opt.dict_size = dict = dictionaryFor(in.size(), opt.dict_size);
    opt.lc = lc, opt.lp = 0, opt.pb = pb;
    if (voxels && opt.mode == LZMA_MODE_NORMAL) opt.mf = LZMA_MF_HC4, opt.nice_len = std::max<uint32_t>(opt.nice_len, 128);
    lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
    std::vector<uint8_t> out(in.size() + in.size() / 8 + 4096);
    size_t pos = 0;
    if (lzma_raw_buffer_encode(filters, nullptr, in.data(), in.size(), out.data(), &pos, out.size()) != LZMA_OK)
        return {};
    out.resize(pos);
    return out;
}

// The same, in parts of `part` bytes compressed by `threads` workers: each part is a raw
// LZMA2 stream of its own, whose first chunk resets the dictionary and the properties, so
// that the parts with their end markers dropped (but the last's) are one stream (LZMA2
// allows a reset at any chunk; liblzma decodes it as one). Empty on failure.
std::vector<uint8_t> lzma2Parts(std::span<const uint8_t> in, uint64_t part, unsigned threads, uint32_t preset,
                                uint32_t lc, uint32_t pb, uint32_t& dict, bool voxels) {
    if (in.size() <= 2 * part) return lzma2(in, preset, lc, pb, dict, voxels);
    const size_t n = size_t((in.size() + part - 1) / part);
    std::vector<std::vector<uint8_t>> parts(n);
    std::vector<uint32_t> dicts(n, 0);
    detail::parallelFor(n, threads, [&](uint64_t i) {
        const size_t begin = size_t(i * part), end = std::min(in.size(), size_t(begin + part));
        // One dictionary size for all parts: the one the whole would take, at most.
        parts[i] = lzma2(in.subspan(begin, end - begin), preset, lc, pb, dicts[i], voxels);
    });
    std::vector<uint8_t> out;
    dict = 0;
    for (size_t i = 0; i < n; ++i) {
        if (parts[i].empty() || parts[i].back() != 0) return {};
        dict = std::max(dict, dicts[i]);
        out.insert(out.end(), parts[i].begin(), parts[i].end() - (i + 1 < n ? 1 : 0));
        std::vector<uint8_t>().swap(parts[i]);
    }
    return out;
}

}  // namespace

bool compressSections(std::vector<PendingSection>& sections, uint32_t preset, unsigned threads, uint64_t part) {
    if (part == 0) part = kDefaultPartBytes;
    std::vector<std::vector<uint8_t>> packed(sections.size());
    // Sections of several parts take every worker in turn, the others one each (together).
    std::vector<size_t> large, small;
    for (size_t i = 0; i < sections.size(); ++i) (sections[i].bytes.size() > 2 * part ? large : small).push_back(i);
    auto one = [&](uint64_t i, unsigned workers) {
        const PendingSection& s = sections[i];
        if (s.id == kSectionFeatures || s.bytes.size() < 2 * kSectionAlignment) return;
        // Two parameter sets: LZMA's default (lc 3, pb 2: records of 4-byte fields) and
        // one for byte streams (lc 4, pb 0: codec 6 codes); the smaller wins. HDAT, the
        // largest, takes the second only.
        std::vector<uint8_t> best;
        uint32_t bestDict = 0;
        // BDAT takes the first only (bricks, block codes or voxels, are not byte streams).
        for (const auto& [lc, pb] : {std::pair<uint32_t, uint32_t>{3, 2}, {4, 0}}) {
            if (s.id == kSectionHfData && lc == 3) continue;
            if (s.id == kSectionBrickData && lc == 4) continue;
            uint32_t dict = 0;
            std::vector<uint8_t> c = lzma2Parts(s.bytes, part, workers, preset, lc, pb, dict, s.id == kSectionBrickData);
            if (!c.empty() && (best.empty() || c.size() < best.size())) best.swap(c), bestDict = dict;
        }
        // Worth it only where the file gets smaller by at least one alignment unit.
        if (best.empty() || best.size() + kCompressedHeaderSize + kSectionAlignment > s.bytes.size()) return;
        std::vector<uint8_t>& out = packed[i];
        put32(out, kCompressionLzma2);
        put32(out, bestDict);
        const uint64_t size = s.bytes.size();
        put32(out, uint32_t(size));
        put32(out, uint32_t(size >> 32));
        out.insert(out.end(), best.begin(), best.end());
    };
    for (const size_t i : large) one(i, threads);
    detail::parallelFor(small.size(), threads, [&](uint64_t k) { one(small[k], 1); });
    bool any = false;
    for (size_t i = 0; i < sections.size(); ++i)
        if (!packed[i].empty()) {
            sections[i].bytes = std::move(packed[i]);
            sections[i].flags |= kSectionFlagCompressed;
            any = true;
        }
    return any;
}

namespace {

// Where an LZMA2 stream may be decoded in parts: the chunks after the first that reset the
// dictionary, the state and the properties (control byte 0xE0 and above), with the offsets
// of each in the stream and in its output. Empty unless the chunk headers are consistent
// up to an end marker at the stream's last byte and add up to `size` bytes (any other
// stream is left to the sequential decoder, which names what is wrong with it).
struct PartStart {
    size_t in;
    uint64_t out;
};
std::vector<PartStart> partStarts(std::span<const uint8_t> s, uint64_t size) {
    std::vector<PartStart> starts;
    size_t pos = 0;
    uint64_t produced = 0;
    while (pos < s.size()) {
        const uint8_t c = s[pos];
        if (c == 0) {
            if (pos + 1 != s.size() || produced != size) return {};
            return starts.size() > 1 ? starts : std::vector<PartStart>{};
        }
        if (c >= 0xE0 || pos == 0) starts.push_back({pos, produced});
        if (c == 1 || c == 2) {
            if (s.size() - pos < 3) return {};
            const uint64_t n = (uint64_t(s[pos + 1]) << 8 | s[pos + 2]) + 1;
            if (s.size() - pos - 3 < n) return {};
            pos += 3 + size_t(n), produced += n;
        } else if (c >= 0x80) {
            const size_t header = c >= 0xC0 ? 6 : 5;
            if (s.size() - pos < header) return {};
            const uint64_t unpacked = (uint64_t(c & 0x1F) << 16 | uint64_t(s[pos + 1]) << 8 | s[pos + 2]) + 1;
            const uint64_t packed = (uint64_t(s[pos + 3]) << 8 | s[pos + 4]) + 1;
            if (s.size() - pos - header < packed) return {};
            pos += header + size_t(packed), produced += unpacked;
        } else {
            return {};
        }
        if (produced > size) return {};
    }
    return {};
}

// Decodes a stream in the parts partStarts found, in parallel, into out (size bytes);
// false where a part does not decode to exactly its bytes.
bool decodeParts(std::span<const uint8_t> s, const std::vector<PartStart>& starts, uint64_t size, uint32_t dict,
                 std::vector<uint8_t>& out) {
    out.assign(size_t(size), 0);
    std::atomic<bool> ok{true};
    detail::parallelFor(starts.size(), 0, [&](uint64_t i) {
        if (!ok) return;
        const size_t inEnd = i + 1 < starts.size() ? starts[i + 1].in : s.size() - 1;
        const uint64_t outEnd = i + 1 < starts.size() ? starts[i + 1].out : size;
        std::vector<uint8_t> in(s.begin() + ptrdiff_t(starts[i].in), s.begin() + ptrdiff_t(inEnd));
        in.push_back(0);  // the end marker of a part on its own
        lzma_options_lzma opt{};
        opt.dict_size = dict;
        lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
        size_t inPos = 0, outPos = size_t(starts[i].out);
        if (lzma_raw_buffer_decode(filters, nullptr, in.data(), &inPos, in.size(), out.data(), &outPos, size_t(outEnd)) !=
                LZMA_OK ||
            inPos != in.size() || outPos != outEnd)
            ok = false;
    });
    return ok;
}

}  // namespace

Status decompressSection(std::span<const uint8_t> stored, uint64_t maxBytes, const std::string& where,
                         std::vector<uint8_t>& out) {
    auto bad = [&](const std::string& m) { return Status(ErrorCode::kCorrupt, where + ": " + m); };
    if (stored.size() < kCompressedHeaderSize)
        return bad("compressed section of " + num(stored.size()) + " bytes is shorter than its 16-byte header");
    const uint32_t method = get32(stored.data()), dict = get32(stored.data() + 4);
    uint64_t size = 0;
    std::memcpy(&size, stored.data() + 8, 8);
    if (method != kCompressionLzma2) return bad("Compression is " + num(method) + " (expected 1, LZMA2)");
    // The largest dictionary the content needs: its size rounded up to a power of two
    // (computed without overflow for any stated size).
    const uint64_t needed = size >= kMaxDictionary ? kMaxDictionary
                                                   : std::max<uint64_t>(kMinDictionary, std::bit_ceil(std::max<uint64_t>(size, 1)));
    if (!std::has_single_bit(dict) || dict < kMinDictionary || dict > kMaxDictionary || dict > needed)
        return bad("Dictionary_Size " + num(dict) + " (expected a power of two from 4096 to 2^26, at most the " +
                   "uncompressed size rounded up to one)");
    if (size == 0) return bad("Uncompressed_Size is zero");
    if (size > maxBytes)
        return Status(ErrorCode::kLimitExceeded, where + ": Uncompressed_Size " + num(size) +
                                                     " exceeds the reader's limit of " + num(maxBytes) + " bytes");
    // A stream written in parts (WriteOptions::compressionPartBytes) decodes in parallel.
    const std::span<const uint8_t> stream = stored.subspan(kCompressedHeaderSize);
    if (const std::vector<PartStart> starts = partStarts(stream, size); !starts.empty())
        if (decodeParts(stream, starts, size, dict, out)) return Status::ok();
    lzma_options_lzma opt{};
    opt.dict_size = dict;
    lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
    lzma_stream strm = LZMA_STREAM_INIT;
    if (lzma_raw_decoder(&strm, filters) != LZMA_OK)
        return Status(ErrorCode::kOutOfMemory, where + ": cannot start the LZMA2 decoder");
    struct End {
        lzma_stream* s;
        ~End() { lzma_end(s); }
    } end{&strm};
    // The output grows with what the stream actually decodes, up to the stated size and one
    // byte more (which tells an overlong stream).
    out.assign(size_t(std::min<uint64_t>(size + 1, std::max<uint64_t>(stored.size() * 8, 1u << 16))), 0);
    strm.next_in = stored.data() + kCompressedHeaderSize;
    strm.avail_in = stored.size() - kCompressedHeaderSize;
    strm.next_out = out.data();
    strm.avail_out = out.size();
    lzma_ret ret = LZMA_OK;
    for (;;) {
        ret = lzma_code(&strm, LZMA_FINISH);
        if (ret != LZMA_OK) break;
        if (strm.avail_out == 0) {
            if (out.size() > size) break;  // more than Uncompressed_Size
            const size_t done = out.size();
            out.resize(size_t(std::min<uint64_t>(size + 1, uint64_t(done) * 2)));
            strm.next_out = out.data() + done;
            strm.avail_out = out.size() - done;
        } else if (strm.avail_in == 0) {
            break;  // the stream ended without its end marker
        }
    }
    const uint64_t produced = strm.total_out;
    if (ret == LZMA_MEM_ERROR) return Status(ErrorCode::kOutOfMemory, where + ": out of memory in the LZMA2 decoder");
    if (ret == LZMA_STREAM_END && produced == size && strm.avail_in == 0) {
        out.resize(size_t(size));
        return Status::ok();
    }
    if (ret == LZMA_STREAM_END && strm.avail_in)
        return bad("LZMA2 stream ends " + num(strm.avail_in) + " bytes before the section's end");
    if (produced != size || ret == LZMA_STREAM_END)
        return bad("LZMA2 stream decodes to " + std::string(produced > size ? "more than " : "") +
                   num(std::min<uint64_t>(produced, size + 1) - (produced > size ? 1 : 0)) +
                   " bytes, Uncompressed_Size is " + num(size));
    return bad(ret == LZMA_OK ? "LZMA2 stream is truncated (no end marker)"
                              : "LZMA2 stream is corrupt (liblzma error " + num(uint32_t(ret)) + " after " +
                                    num(strm.total_in) + " bytes)");
}

Status decompressSections(Container& c, const ReadOptions& opt) {
    if (!(c.info.features & kFeatureCompressed)) return Status::ok();
    std::vector<std::vector<uint8_t>> plain(c.info.sections.size());
    c.stored = c.info.sections;
    uint64_t total = 0;
    bool any = false;
    for (size_t i = 0; i < c.info.sections.size(); ++i) {
        const SectionInfo& s = c.info.sections[i];
        if (!(s.flags & kSectionFlagCompressed)) continue;
        const std::string where = "section " + sectionName(s.id) + " at offset " + num(s.offset);
        if (s.id == kSectionFeatures) return Status(ErrorCode::kCorrupt, where + ": FEAT cannot be compressed");
        QS_RETURN_IF_ERROR(decompressSection(c.file.subspan(size_t(s.offset), size_t(s.size)),
                                             opt.maxBytes - std::min(opt.maxBytes, total), where, plain[i]));
        total += plain[i].size();
        c.stored[i].uncompressedSize = plain[i].size();
        any = true;
    }
    if (!any) return Status(ErrorCode::kCorrupt, "FEAT declares Compressed_Sections (bit 8) but no section is compressed");
    // HDAT and BDAT in buffers of their own (see Container::separate).
    c.separate.assign(plain.size(), nullptr);
    for (size_t i = 0; i < plain.size(); ++i) {
        SectionInfo& s = c.info.sections[i];
        if (plain[i].empty() || (s.id != kSectionHfData && s.id != kSectionBrickData)) continue;
        s.size = plain[i].size();
        c.separate[i] = std::make_shared<const std::vector<uint8_t>>(std::move(plain[i]));
        plain[i].clear();
    }
    // An image of the file with every other decompressed section appended past its end, so
    // that the sections stored plainly keep their offsets (and messages about them stay true).
    uint64_t cursor = align64(c.file.size());
    for (const auto& p : plain)
        if (!p.empty()) cursor = align64(cursor + p.size());
    auto image = std::make_shared<std::vector<uint64_t>>(size_t(cursor / 8), 0);
    uint8_t* base = reinterpret_cast<uint8_t*>(image->data());
    std::memcpy(base, c.file.data(), c.file.size());
    cursor = align64(c.file.size());
    for (size_t i = 0; i < plain.size(); ++i) {
        if (plain[i].empty()) continue;
        SectionInfo& s = c.info.sections[i];
        std::memcpy(base + cursor, plain[i].data(), plain[i].size());
        s.offset = cursor;
        s.size = plain[i].size();
        cursor = align64(cursor + plain[i].size());
    }
    c.file = {base, size_t(cursor)};
    c.owned = std::move(image);
    return Status::ok();
}

}  // namespace qs::io_detail
