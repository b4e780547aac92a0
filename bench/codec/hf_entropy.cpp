// qs_hf_entropy FILE.qs... [--json]: how many bits a height could cost under other
// predictors and coders than the file's, measured on its own heightfields, and how many
// of its heightfield records repeat (what content-addressed sharing would save).
//
// Every stored heightfield is decoded over its domain. For each, the residuals of:
//   - MED, the median edge detector of LOCO-I / JPEG-LS (predicts from the left, upper and
//     upper-left samples), over the whole heightfield in raster order;
//   - MED over the "thickness", the heightfield minus the next lower stored top of the same
//     gstack over the same domain (layer boundaries of one column are correlated), where
//     there is one;
//   - MED restarted in every B × B block (B = 8, 16, 32; each block decodable on its own,
//     its first sample against the heightfield's minimum): what an entropy-coded codec
//     with random access to a block could use;
// and their costs:
//   - order-0 entropy of the residuals per heightfield (what an arithmetic or ANS coder
//     with one static model per heightfield approaches; the model itself not counted);
//   - Rice codes with the best parameter per 8 × 8 block (4 bits each), as codec 5 codes
//     its residuals: never below 1 bit a sample.
// Duplicates: records with the same codec, parameter, base and payload whose owners have
// the same width and height (the `Shared_Heightfields` condition); their records and
// payloads are what sharing would save.
//
// Bits are per stored height (the samples of the stored heightfields). The file's figure
// is its heightfield payloads (HDAT) over the same samples.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <lzma.h>
#include <zstd.h>

#include "qs/codec.h"
#include "qs/inspect.h"
#include "qs/io.h"

namespace {

using namespace qs;

double entropyBits(const std::vector<int64_t>& r) {
    std::unordered_map<int64_t, uint64_t> count;
    for (const int64_t v : r) ++count[v];
    const double n = double(r.size());
    double bits = 0;
    for (const auto& [value, c] : count) bits -= double(c) * std::log2(double(c) / n);
    return bits;
}

double riceBits(const std::vector<int64_t>& r, uint32_t w, uint32_t h, uint32_t B) {
    double total = 0;
    for (uint32_t by = 0; by < h; by += B)
        for (uint32_t bx = 0; bx < w; bx += B) {
            double best = 1e300;
            for (int k = 0; k < 24; ++k) {
                double bits = 4;
                for (uint32_t y = by; y < std::min(h, by + B); ++y)
                    for (uint32_t x = bx; x < std::min(w, bx + B); ++x) {
                        const int64_t v = r[size_t(y) * w + x];
                        const uint64_t z = v >= 0 ? uint64_t(v) * 2 : uint64_t(-v) * 2 - 1;
                        bits += double(z >> k) + 1 + k;
                    }
                best = std::min(best, bits);
            }
            total += best;
        }
    return total;
}

int64_t med(int64_t a, int64_t b, int64_t c) {
    if (c >= std::max(a, b)) return std::min(a, b);
    if (c <= std::min(a, b)) return std::max(a, b);
    return a + b - c;
}

// MED residuals of f (w × h), restarted every `block` samples in x and y (0: never).
std::vector<int64_t> medResiduals(const std::vector<int64_t>& f, uint32_t w, uint32_t h, uint32_t block) {
    const int64_t lowest = *std::min_element(f.begin(), f.end());
    std::vector<int64_t> r(f.size());
    auto F = [&](uint32_t x, uint32_t y) { return f[size_t(y) * w + x]; };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const bool left = block ? x % block != 0 : x > 0, up = block ? y % block != 0 : y > 0;
            int64_t p;
            if (!left && !up) p = lowest;
            else if (!up) p = F(x - 1, y);
            else if (!left) p = F(x, y - 1);
            else p = med(F(x - 1, y), F(x, y - 1), F(x - 1, y - 1));
            r[size_t(y) * w + x] = F(x, y) - p;
        }
    return r;
}

// Residuals as bytes for a general-purpose coder: zigzag value z as one byte when z < 255,
// else 255 and z as 4 bytes little-endian.
void appendResidualBytes(const std::vector<int64_t>& r, std::vector<uint8_t>& out) {
    for (const int64_t v : r) {
        const uint64_t z = v >= 0 ? uint64_t(v) * 2 : uint64_t(-v) * 2 - 1;
        if (z < 255) {
            out.push_back(uint8_t(z));
        } else {
            out.push_back(255);
            for (int b = 0; b < 4; ++b) out.push_back(uint8_t(z >> (8 * b)));
        }
    }
}

// Bytes of raw LZMA2 (no container) at preset 9e with literal context bits lc.
uint64_t lzmaBytes(const std::vector<uint8_t>& in, uint32_t lc, bool reversed = false) {
    if (reversed) {
        // Bit-reversed bytes: the literal context (the previous byte's high lc bits) then
        // tells small residuals apart.
        std::vector<uint8_t> rev(in.size());
        for (size_t i = 0; i < in.size(); ++i) {
            uint8_t b = in[i], o = 0;
            for (int k = 0; k < 8; ++k) o |= uint8_t(((b >> k) & 1) << (7 - k));
            rev[i] = o;
        }
        return lzmaBytes(rev, lc);
    }
    lzma_options_lzma opt;
    lzma_lzma_preset(&opt, 9 | LZMA_PRESET_EXTREME);
    opt.lc = lc;
    opt.lp = 0;
    opt.pb = 0;
    lzma_filter filters[2] = {{LZMA_FILTER_LZMA2, &opt}, {LZMA_VLI_UNKNOWN, nullptr}};
    std::vector<uint8_t> out(in.size() + in.size() / 2 + 1024);
    size_t pos = 0;
    if (lzma_raw_buffer_encode(filters, nullptr, in.data(), in.size(), out.data(), &pos, out.size()) != LZMA_OK)
        return UINT64_MAX;
    return pos;
}

uint64_t zstdBytes(const std::vector<uint8_t>& in) {
    std::vector<uint8_t> out(ZSTD_compressBound(in.size()));
    const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 19);
    return ZSTD_isError(n) ? UINT64_MAX : n;
}

// Code length of an adaptive binary arithmetic coder (12-bit probabilities, shift 4, as a
// range coder realises within a fraction of a percent) over the zigzag residuals of a
// w × h field in raster order: the context is the sum of the left and upper residuals'
// zigzag values, bucketed 0, 1, 2, 3-4, 5-8, 9+; each residual is unary up to 14 with a
// probability per (context, position), then Exp-Golomb with a probability per bit position.
double adaptiveBits(const std::vector<int64_t>& r, uint32_t w, uint32_t h) {
    constexpr int kContexts = 6, kUnary = 14;
    std::vector<uint16_t> unary(kContexts * kUnary, 2048), expo(64, 2048), mant(64, 2048);
    double bits = 0;
    auto code = [&](uint16_t& p, int bit) {
        const double q = double(p) / 4096.0;
        bits -= std::log2(bit ? 1.0 - q : q);
        if (bit) p -= p >> 4;
        else p += (4096 - p) >> 4;
    };
    auto zig = [&](int64_t v) { return v >= 0 ? uint64_t(v) * 2 : uint64_t(-v) * 2 - 1; };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const uint64_t a = x ? zig(r[size_t(y) * w + x - 1]) : 0, b = y ? zig(r[size_t(y - 1) * w + x]) : 0;
            const uint64_t sum = a + b;
            const int c = sum < 3 ? int(sum) : sum < 5 ? 3 : sum < 9 ? 4 : 5;
            const uint64_t z = zig(r[size_t(y) * w + x]);
            int k = 0;
            for (; k < kUnary; ++k) {
                const int stop = z == uint64_t(k);
                code(unary[size_t(c) * kUnary + k], !stop);
                if (stop) break;
            }
            if (k < kUnary) continue;
            const uint64_t e = z - kUnary + 1;  // >= 1: Exp-Golomb of e
            const int nb = 63 - std::countl_zero(e);
            for (int i = 0; i < nb; ++i) code(expo[i], 1);
            code(expo[nb], 0);
            for (int i = nb - 1; i >= 0; --i) code(mant[i], int((e >> i) & 1));
        }
    return bits;
}

struct Figures {
    std::string file;
    uint64_t records = 0, samples = 0, withLower = 0, payloadBytes = 0;
    double med = 0, thickness = 0, bestOfBoth = 0, blockMed[3] = {0, 0, 0}, riceMed = 0;
    uint64_t duplicateRecords = 0, duplicateBytes = 0, fileBytes = 0;
    // General-purpose coders over the MED residual bytes: each field alone (LZMA2 lc 0 and
    // 4, zstd -19), and all fields concatenated in record order (LZMA2 lc 4).
    uint64_t lzmaField[2] = {0, 0}, zstdField = 0, lzmaAll = 0;
    double adaptive = 0;
};

Figures measure(const std::string& path) {
    Figures fg;
    fg.file = path;
    QuadStack q = readFile(path).value();
    const QuadStackSections& s = q.sections();
    const std::vector<layout::Rect> domains = heightfieldDomains(q);
    const uint64_t n = q.heightfieldCount();
    fg.records = n;
    fg.payloadBytes = s.heightfieldData.size();
    fg.fileBytes = std::filesystem::file_size(path);
    std::vector<std::vector<uint32_t>> heights(n);
    for (uint64_t i = 0; i < n; ++i) {
        const layout::Rect& d = domains[i];
        if (!d.w) continue;
        heights[i].resize(size_t(d.area()));
        const uint64_t size = s.heightfields[i + 1].offset - s.heightfields[i].offset;
        const Status st = decodeHeightfield(s.heightfields[i], s.heightfieldData.data() + s.heightfields[i].offset,
                                            size, d.w, d.h, heights[i]);
        if (!st.isOk()) {
            std::fprintf(stderr, "%s: heightfield %llu: %s\n", path.c_str(), (unsigned long long)i, st.toString().c_str());
            std::exit(2);
        }
        fg.samples += heights[i].size();
    }
    // The next lower stored top of the same gstack over the same domain.
    std::vector<int64_t> lower(n, -1);
    for (uint64_t node = 0; node < q.nodeCount(); ++node) {
        int64_t last = -1;
        for (uint32_t k = s.nodes[node].firstInterval; k < s.nodes[node + 1].firstInterval; ++k) {
            const uint32_t t = s.intervals[k].top;
            if (t & layout::kInlineTop) continue;
            if (last >= 0 && lower[t] < 0 && s.heightfields[last].depth == s.heightfields[t].depth &&
                domains[last].w == domains[t].w && domains[last].h == domains[t].h)
                lower[t] = last;
            last = t;
        }
    }
    std::map<std::string, uint64_t> seen;
    std::vector<uint8_t> allBytes;
    for (uint64_t i = 0; i < n; ++i) {
        const layout::Rect& d = domains[i];
        if (!d.w) continue;
        const std::vector<int64_t> f(heights[i].begin(), heights[i].end());
        const std::vector<int64_t> r = medResiduals(f, d.w, d.h, 0);
        const double e = entropyBits(r);
        fg.med += e;
        fg.riceMed += riceBits(r, d.w, d.h, 8);
        fg.adaptive += adaptiveBits(r, d.w, d.h);
        {
            std::vector<uint8_t> bytes;
            appendResidualBytes(r, bytes);
            fg.lzmaField[0] += lzmaBytes(bytes, 4, true);
            fg.lzmaField[1] += lzmaBytes(bytes, 4);
            fg.zstdField += zstdBytes(bytes);
            allBytes.insert(allBytes.end(), bytes.begin(), bytes.end());
        }
        double t = e;
        if (lower[i] >= 0) {
            ++fg.withLower;
            std::vector<int64_t> thick(f.size());
            for (size_t k = 0; k < f.size(); ++k) thick[k] = f[k] - int64_t(heights[size_t(lower[i])][k]);
            t = entropyBits(medResiduals(thick, d.w, d.h, 0));
        }
        fg.thickness += t;
        fg.bestOfBoth += std::min(e, t);
        for (int b = 0; b < 3; ++b) fg.blockMed[b] += entropyBits(medResiduals(f, d.w, d.h, 8u << b));
        // Duplicates: owner size, codec, parameter, base and payload.
        const layout::HeightfieldRecord& rec = s.heightfields[i];
        const uint64_t size = s.heightfields[i + 1].offset - rec.offset;
        std::string key(reinterpret_cast<const char*>(&d.w), 4);
        key.append(reinterpret_cast<const char*>(&d.h), 4);
        key.push_back(char(rec.codec));
        key.push_back(char(rec.param));
        key.append(reinterpret_cast<const char*>(&rec.base), 4);
        key.append(reinterpret_cast<const char*>(s.heightfieldData.data() + rec.offset), size_t(size));
        if (seen.count(key)) {
            ++fg.duplicateRecords;
            fg.duplicateBytes += sizeof(layout::HeightfieldRecord) + size;
        } else {
            seen[key] = i;
        }
    }
    fg.lzmaAll = lzmaBytes(allBytes, 4, true);
    return fg;
}

}  // namespace

int main(int argc, char** argv) {
    bool json = false;
    std::vector<std::string> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--json")) json = true;
        else files.push_back(argv[i]);
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: qs_hf_entropy FILE.qs... [--json]\n");
        return 2;
    }
    if (json) std::printf("[\n");
    for (size_t k = 0; k < files.size(); ++k) {
        const Figures f = measure(files[k]);
        const double s = f.samples ? double(f.samples) : 1.0;
        if (json) {
            std::printf("  {\"file\": \"%s\", \"records\": %llu, \"samples\": %llu, \"with_lower\": %llu, "
                        "\"bits_per_height\": {\"file\": %.4f, \"med_entropy\": %.4f, \"thickness_entropy\": %.4f, "
                        "\"best_of_both\": %.4f, \"block_med_entropy\": {\"8\": %.4f, \"16\": %.4f, \"32\": %.4f}, "
                        "\"med_rice_8x8\": %.4f}, \"duplicate_records\": %llu, \"duplicate_bytes\": %llu, "
                        "\"file_bytes\": %llu}%s\n",
                        f.file.c_str(), (unsigned long long)f.records, (unsigned long long)f.samples,
                        (unsigned long long)f.withLower, 8.0 * double(f.payloadBytes) / s, f.med / s,
                        f.thickness / s, f.bestOfBoth / s, f.blockMed[0] / s, f.blockMed[1] / s, f.blockMed[2] / s,
                        f.riceMed / s, (unsigned long long)f.duplicateRecords, (unsigned long long)f.duplicateBytes,
                        (unsigned long long)f.fileBytes, k + 1 < files.size() ? "," : "");
            continue;
        }
        std::printf("%s: %llu stored heightfields (%llu over a lower top of the same domain), %llu heights\n",
                    f.file.c_str(), (unsigned long long)f.records, (unsigned long long)f.withLower,
                    (unsigned long long)f.samples);
        std::printf("  bits per height: file %.3f | MED entropy %.3f | thickness %.3f (best of both per field %.3f)"
                    " | block MED 8: %.3f, 16: %.3f, 32: %.3f | MED Rice 8x8 %.3f\n",
                    8.0 * double(f.payloadBytes) / s, f.med / s, f.thickness / s, f.bestOfBoth / s,
                    f.blockMed[0] / s, f.blockMed[1] / s, f.blockMed[2] / s, f.riceMed / s);
        std::printf("  MED residual bytes: per field LZMA2 lc4 bit-reversed %.3f, lc4 %.3f, zstd-19 %.3f | all fields LZMA2 bit-reversed %.3f | adaptive binary %.3f\n",
                    8.0 * double(f.lzmaField[0]) / s, 8.0 * double(f.lzmaField[1]) / s, 8.0 * double(f.zstdField) / s,
                    8.0 * double(f.lzmaAll) / s, f.adaptive / s);
        std::printf("  repeated records: %llu, %llu bytes (%.2f%% of the file's %llu)\n",
                    (unsigned long long)f.duplicateRecords, (unsigned long long)f.duplicateBytes,
                    f.fileBytes ? 100.0 * double(f.duplicateBytes) / double(f.fileBytes) : 0.0,
                    (unsigned long long)f.fileBytes);
    }
    if (json) std::printf("]\n");
    return 0;
}
