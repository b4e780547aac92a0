// Heightfield codecs (paper §5.4): constant, raw16 (offset from a base), raw32, and the
// choice between them and the block codec (block_codec.cpp).
#include "qs/codec.h"

#include <algorithm>
#include <string>

namespace qs {

namespace {

using layout::HfCodec;

void appendLe16(std::vector<uint8_t>& out, uint16_t v) {
    out.push_back(uint8_t(v));
    out.push_back(uint8_t(v >> 8));
}
void appendLe32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
void padTo4(std::vector<uint8_t>& out) {
    while (out.size() % 4) out.push_back(0);
}

uint64_t rawPayloadSize(HfCodec codec, uint64_t samples) {
    switch (codec) {
        case HfCodec::kConstant: return 0;
        case HfCodec::kRaw16: return (samples * 2 + 3) / 4 * 4;
        case HfCodec::kRaw32: return samples * 4;
        default: return 0;
    }
}

// Quantisation codes: heights on the grid {k · step < top} ∪ {top} map to k (top to
// ceil(top / step)); returns false when some height is off the grid.
bool toGridCodes(std::span<const uint32_t> heights, uint32_t step, uint32_t top, std::vector<uint32_t>& codes) {
    const uint32_t topCode = uint32_t((uint64_t(top) + step - 1) / step);
    codes.resize(heights.size());
    for (size_t i = 0; i < heights.size(); ++i) {
        const uint32_t v = heights[i];
        if (v == top)
            codes[i] = topCode;
        else if (v < top && v % step == 0)
            codes[i] = v / step;
        else
            return false;
    }
    return true;
}

Status encodeRaw(std::span<const uint32_t> heights, uint32_t mn, uint32_t mx, layout::HeightfieldRecord& rec,
                 std::vector<uint8_t>& out) {
    if (uint64_t(mx) - mn <= 0xFFFF) {
        rec.codec = uint8_t(HfCodec::kRaw16);
        rec.base = mn;
        out.reserve(out.size() + heights.size() * 2 + 4);
        for (uint32_t v : heights) appendLe16(out, uint16_t(v - mn));
    } else {
        rec.codec = uint8_t(HfCodec::kRaw32);
        rec.base = 0;
        out.reserve(out.size() + heights.size() * 4);
        for (uint32_t v : heights) appendLe32(out, v);
    }
    padTo4(out);
    return Status::ok();
}

// Codecs 1-3 (spec §7.2-7.4).
Status validateRaw(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                   uint32_t h, HeightfieldPayloadStats* stats) {
    const uint64_t n = uint64_t(w) * h;
    const auto codec = static_cast<HfCodec>(rec.codec);
    if (rec.param != 0)
        return {ErrorCode::kCorrupt, std::string(codecName(rec.codec)) + " heightfield has a non-zero parameter"};
    if (codec == HfCodec::kRaw32 && rec.base != 0) return {ErrorCode::kCorrupt, "raw32 heightfield has a non-zero base"};
    const uint64_t want = rawPayloadSize(codec, n);
    if (size != want)
        return {ErrorCode::kCorrupt,  // spec §7.1: a payload that breaks its codec's rules
                "heightfield payload is " + std::to_string(size) + " bytes, codec " + codecName(rec.codec) + " over " +
                    std::to_string(w) + "x" + std::to_string(h) + " needs " + std::to_string(want)};
    if (codec == HfCodec::kRaw16 && rec.base > 0xFFFFFFFFu - 0xFFFFu) {
        // base + u16 must not wrap: check the actual samples.
        for (uint64_t i = 0; i < n; ++i) {
            const uint32_t v = uint32_t(payload[2 * i]) | uint32_t(payload[2 * i + 1]) << 8;
            if (uint64_t(rec.base) + v > 0xFFFFFFFFu)
                return {ErrorCode::kCorrupt, "raw16 heightfield sample overflows 32 bits"};
        }
    }
    if (stats) {
        stats->samples = n;
        stats->totalBytes = size;
        stats->residualBytes = n * (codec == HfCodec::kRaw16 ? 2 : codec == HfCodec::kRaw32 ? 4 : 0);
        stats->guardBytes = size - stats->residualBytes;
    }
    return Status::ok();
}

uint32_t sampleAny(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t lx,
                   uint32_t ly) {
    return heightfieldSample(rec, payload, w, lx, ly);
}

// Sample by sample: the raw codecs' samples are independent.
void decodeRectBySample(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint32_t w, uint32_t,
                        const layout::Rect& r, uint32_t* out) {
    for (uint32_t y = 0; y < r.h; ++y)
        for (uint32_t x = 0; x < r.w; ++x) out[size_t(y) * r.w + x] = heightfieldSample(rec, payload, w, r.x0 + x, r.y0 + y);
}

// Index = id - 1.
constexpr CodecInfo kCodecs[] = {
    {HfCodec::kConstant, "constant", "constant", validateRaw, sampleAny, decodeRectBySample},
    {HfCodec::kRaw16, "raw16", "raw16", validateRaw, sampleAny, decodeRectBySample},
    {HfCodec::kRaw32, "raw32", "raw32", validateRaw, sampleAny, decodeRectBySample},
    {HfCodec::kBlock, "block", "block", detail::blockValidate, sampleAny, detail::blockDecodeRect},
    {HfCodec::kRice, "rice", "rice", detail::riceValidate, sampleAny, detail::riceDecodeRect},
};
static_assert(std::size(kCodecs) == layout::kHfCodecSlots - 1, "one table entry per codec id");
constexpr bool idsAreIndices() {
    for (size_t i = 0; i < std::size(kCodecs); ++i)
        if (size_t(kCodecs[i].id) != i + 1) return false;
    return true;
}
static_assert(idsAreIndices(), "kCodecs[i] has id i + 1");

}  // namespace

std::span<const CodecInfo> codecTable() { return kCodecs; }

const CodecInfo* findCodec(uint8_t id) {
    const uint32_t slot = codecSlot(id);
    return slot ? &kCodecs[slot - 1] : nullptr;
}

const char* codecName(uint8_t codec) {
    const CodecInfo* c = findCodec(codec);
    return c ? c->name : "unknown";
}

uint64_t heightfieldEncodeBound(uint32_t w, uint32_t h) {
    uint64_t bound = uint64_t(w) * h * 4;
    for (uint32_t p = detail::kBlockMinLog2; p <= detail::kBlockMaxLog2; ++p)
        bound = std::max({bound, detail::blockEncodeBound(w, h, p), detail::riceEncodeBound(w, h, p)});
    return bound;
}

Status encodeHeightfield(std::span<const uint32_t> heights, uint32_t w, uint32_t h, const HfEncodeOptions& options,
                         layout::HeightfieldRecord& rec, std::vector<uint8_t>& out) {
    const uint64_t n = uint64_t(w) * h;
    if (heights.size() != n || n == 0)
        return {ErrorCode::kInvalidArgument, "heightfield of " + std::to_string(heights.size()) +
                                                 " samples does not match " + std::to_string(w) + "x" +
                                                 std::to_string(h)};
    const uint32_t bs = options.blockSize;
    if (bs != 0 && bs != 4 && bs != 8 && bs != 16)
        return {ErrorCode::kInvalidArgument, "block size must be 0 (any), 4, 8 or 16, got " + std::to_string(bs)};
    if (options.quantStep == 0) return {ErrorCode::kInvalidArgument, "quantisation step must be at least 1"};
    const auto [mnIt, mxIt] = std::minmax_element(heights.begin(), heights.end());
    const uint32_t mn = *mnIt, mx = *mxIt;
    rec = {};
    const size_t start = out.size();
    rec.offset = start;
    if (mn == mx) {
        rec.codec = uint8_t(HfCodec::kConstant);
        rec.base = mn;
        return Status::ok();
    }
    if (options.codec == CodecChoice::kRaw) return encodeRaw(heights, mn, mx, rec, out);
    // Under auto and best, raw wins ties; a block or Rice payload is never smaller than its
    // header words and guard, so a field whose raw payload fits in that needs no trial.
    const uint64_t rawSize = rawPayloadSize(uint64_t(mx) - mn <= 0xFFFF ? HfCodec::kRaw16 : HfCodec::kRaw32, n);
    const bool rawAllowed = options.codec == CodecChoice::kAuto || options.codec == CodecChoice::kBest;
    if (rawAllowed && rawSize <= 4 * detail::kBlockHeaderWords + detail::kBlockGuardBytes)
        return encodeRaw(heights, mn, mx, rec, out);

    // Block candidates in code space; the smallest payload wins (raw too under auto).
    std::vector<uint32_t> gridCodes;
    const bool quantized =
        options.quantStep > 1 && toGridCodes(heights, options.quantStep, options.quantTop, gridCodes);
    std::span<const uint32_t> codes = quantized ? std::span<const uint32_t>(gridCodes) : heights;
    const uint32_t codeBase = quantized ? *std::min_element(gridCodes.begin(), gridCodes.end()) : mn;
    const uint32_t step = quantized ? options.quantStep : 1, top = quantized ? options.quantTop : UINT32_MAX;
    // Candidates: each allowed block size of the block codec and, when allowed, of the
    // Rice codec; the smallest payload wins (the block codec on ties).
    const bool tryBlock = options.codec != CodecChoice::kRice;
    const bool tryRice = options.codec == CodecChoice::kRice || options.codec == CodecChoice::kBest;
    std::vector<uint8_t> best;
    uint32_t bestLog2 = 0;
    HfCodec bestCodec = HfCodec::kBlock;
    Status lastError;
    if (tryBlock) {
        const Status st = detail::blockEncodeSmallest(codes, w, h, bs, codeBase, step, top, best, bestLog2);
        if (!st) lastError = st, best.clear();
    }
    for (uint32_t p = detail::kBlockMinLog2; tryRice && p <= detail::kBlockMaxLog2; ++p) {
        if (bs && (1u << p) != bs) continue;
        std::vector<uint8_t> candidate;
        Status st = detail::riceEncode(codes, w, h, p, codeBase, step, top, candidate);
        if (!st) {
            lastError = st;
            continue;
        }
        if (best.empty() || candidate.size() < best.size()) {
            best.swap(candidate);
            bestLog2 = p;
            bestCodec = HfCodec::kRice;
        }
    }
    if (rawAllowed && (best.empty() || rawSize <= best.size())) return encodeRaw(heights, mn, mx, rec, out);
    if (best.empty()) return lastError;
    rec.codec = uint8_t(bestCodec);
    rec.param = uint8_t(bestLog2);
    rec.base = codeBase;
    out.insert(out.end(), best.begin(), best.end());
    return Status::ok();
}

Status validateHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                           uint32_t h) {
    if (uint64_t(w) * h == 0) return {ErrorCode::kCorrupt, "heightfield over an empty domain"};
    const CodecInfo* c = findCodec(rec.codec);
    if (!c) return {ErrorCode::kUnknownCodec, "unknown heightfield codec id " + std::to_string(rec.codec)};
    return c->validate(rec, payload, size, w, h, nullptr);
}

Status decodeHeightfieldRect(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                             uint32_t h, const layout::Rect& r, std::span<uint32_t> out) {
    QS_RETURN_IF_ERROR(validateHeightfield(rec, payload, size, w, h));
    if (r.w == 0 || r.h == 0 || r.x0 >= w || r.y0 >= h || r.w > w - r.x0 || r.h > h - r.y0)
        return {ErrorCode::kOutOfRange, "rectangle is empty or outside the " + std::to_string(w) + "x" +
                                            std::to_string(h) + " heightfield"};
    if (out.size() != r.area())
        return {ErrorCode::kInvalidArgument, "output span does not match the rectangle size"};
    findCodec(rec.codec)->decodeRect(rec, payload, w, h, r, out.data());
    return Status::ok();
}

Status decodeHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload, uint64_t size, uint32_t w,
                         uint32_t h, std::span<uint32_t> out) {
    return decodeHeightfieldRect(rec, payload, size, w, h, {0, 0, w, h}, out);
}

Expected<HeightfieldPayloadStats> analyzeHeightfield(const layout::HeightfieldRecord& rec, const uint8_t* payload,
                                                     uint64_t size, uint32_t w, uint32_t h) {
    if (uint64_t(w) * h == 0) return Status(ErrorCode::kCorrupt, "heightfield over an empty domain");
    const CodecInfo* c = findCodec(rec.codec);
    if (!c) return Status(ErrorCode::kUnknownCodec, "unknown heightfield codec id " + std::to_string(rec.codec));
    HeightfieldPayloadStats st;
    QS_RETURN_IF_ERROR(c->validate(rec, payload, size, w, h, &st));
    return st;
}

}  // namespace qs
