// Heightfield codecs: round trips, random access, bounds and hostile payloads, for every
// codec × block size × field kind × shape.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <tuple>

#include "fields.h"
#include "qs/codec.h"

namespace qs {
namespace {

using test::FieldKind;

struct CodecCase {
    const char* name;
    CodecChoice codec;
    uint32_t blockSize;
};
const CodecCase kCodecs[] = {
    {"raw", CodecChoice::kRaw, 0},      {"block4", CodecChoice::kBlock, 4}, {"block8", CodecChoice::kBlock, 8},
    {"block16", CodecChoice::kBlock, 16}, {"blockany", CodecChoice::kBlock, 0}, {"auto", CodecChoice::kAuto, 0},
    {"rice4", CodecChoice::kRice, 4},     {"rice8", CodecChoice::kRice, 8},   {"rice16", CodecChoice::kRice, 16},
    {"riceany", CodecChoice::kRice, 0},   {"best", CodecChoice::kBest, 0},
};
struct Shape {
    uint32_t w, h;
};
const Shape kShapes[] = {{1, 1}, {1, 37}, {53, 1}, {5, 3}, {37, 29}, {17, 33}, {64, 64}};
const FieldKind kKinds[] = {FieldKind::kConstant, FieldKind::kSmooth, FieldKind::kSteep, FieldKind::kSteps,
                            FieldKind::kNoise,    FieldKind::kFull16, FieldKind::kFull32};

struct Encoded {
    layout::HeightfieldRecord rec{};
    std::vector<uint8_t> payload;
};

HfEncodeOptions blockOptions(uint32_t blockSize, uint32_t step = 1, uint32_t top = UINT32_MAX) {
    HfEncodeOptions o;
    o.codec = CodecChoice::kBlock;
    o.blockSize = blockSize;
    o.quantStep = step;
    o.quantTop = top;
    return o;
}

Encoded encode(const std::vector<uint32_t>& f, uint32_t w, uint32_t h, const HfEncodeOptions& o) {
    Encoded e;
    Status st = encodeHeightfield(f, w, h, o, e.rec, e.payload);
    EXPECT_TRUE(st) << st.toString();
    return e;
}

// Decodes everything a reader can reach: validation, full decode, every sample, a rect.
bool exercise(const layout::HeightfieldRecord& rec, const std::vector<uint8_t>& p, uint32_t w, uint32_t h,
              uint64_t& sink) {
    if (!validateHeightfield(rec, p.data(), p.size(), w, h)) return false;
    std::vector<uint32_t> out(size_t(w) * h);
    EXPECT_TRUE(decodeHeightfield(rec, p.data(), p.size(), w, h, out));
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) sink += heightfieldSample(rec, p.data(), w, x, y);
    for (uint32_t v : out) sink += v;
    return true;
}

using Param = std::tuple<int, int, int>;  // codec, kind, shape

class CodecTest : public ::testing::TestWithParam<Param> {
protected:
    const CodecCase& codec() const { return kCodecs[std::get<0>(GetParam())]; }
    FieldKind kind() const { return kKinds[std::get<1>(GetParam())]; }
    Shape shape() const { return kShapes[std::get<2>(GetParam())]; }
    HfEncodeOptions options() const {
        HfEncodeOptions o;
        o.codec = codec().codec;
        o.blockSize = codec().blockSize;
        return o;
    }
    std::vector<uint32_t> field() const {
        return test::makeField(kind(), shape().w, shape().h, 17 + 31 * std::get<1>(GetParam()) + std::get<2>(GetParam()));
    }
};

TEST_P(CodecTest, RoundTripRandomAccessAndBound) {
    const auto [w, h] = shape();
    const auto f = field();
    const Encoded e = encode(f, w, h, options());
    EXPECT_EQ(e.rec.offset, 0u);
    EXPECT_EQ(e.payload.size() % 4, 0u);
    EXPECT_LE(e.payload.size(), heightfieldEncodeBound(w, h));
    const Status valid = validateHeightfield(e.rec, e.payload.data(), e.payload.size(), w, h);
    ASSERT_TRUE(valid) << valid.toString();
    const bool constant = std::all_of(f.begin(), f.end(), [&](uint32_t v) { return v == f[0]; });
    if (constant) {
        EXPECT_EQ(e.rec.codec, uint8_t(layout::HfCodec::kConstant));
    } else if (codec().codec == CodecChoice::kBlock) {
        EXPECT_EQ(e.rec.codec, uint8_t(layout::HfCodec::kBlock));
        if (codec().blockSize) { EXPECT_EQ(1u << e.rec.param, codec().blockSize); }
    } else if (codec().codec == CodecChoice::kRice) {
        EXPECT_EQ(e.rec.codec, uint8_t(layout::HfCodec::kRice));
        if (codec().blockSize) { EXPECT_EQ(1u << e.rec.param, codec().blockSize); }
    } else if (codec().codec == CodecChoice::kAuto) {
        EXPECT_NE(e.rec.codec, uint8_t(layout::HfCodec::kRice)) << "auto stays within format 1.0";
    } else if (codec().codec == CodecChoice::kRaw) {
        EXPECT_TRUE(e.rec.codec == uint8_t(layout::HfCodec::kRaw16) || e.rec.codec == uint8_t(layout::HfCodec::kRaw32));
    }
    std::vector<uint32_t> out(f.size());
    ASSERT_TRUE(decodeHeightfield(e.rec, e.payload.data(), e.payload.size(), w, h, out));
    EXPECT_EQ(out, f);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            ASSERT_EQ(heightfieldSample(e.rec, e.payload.data(), w, x, y), f[size_t(y) * w + x])
                << "sample (" << x << ", " << y << ")";
    // Rectangles: a middle one and every single row and column edge.
    const std::vector<layout::Rect> rects = {
        {w / 3, h / 3, std::max(1u, w / 2), std::max(1u, h / 2)}, {0, h - 1, w, 1}, {w - 1, 0, 1, h}, {0, 0, w, h}};
    for (const layout::Rect& r : rects) {
        std::vector<uint32_t> part(r.area());
        ASSERT_TRUE(decodeHeightfieldRect(e.rec, e.payload.data(), e.payload.size(), w, h, r, part));
        for (uint32_t y = 0; y < r.h; ++y)
            for (uint32_t x = 0; x < r.w; ++x) { ASSERT_EQ(part[size_t(y) * r.w + x], f[size_t(r.y0 + y) * w + r.x0 + x]); }
    }
    // Auto never loses against raw and block, best against anything, block any and rice
    // any against every fixed block size of their codec.
    const bool anySize = codec().blockSize == 0 && (codec().codec == CodecChoice::kBlock || codec().codec == CodecChoice::kRice);
    if (codec().codec == CodecChoice::kAuto || codec().codec == CodecChoice::kBest || anySize) {
        for (const CodecCase& other : kCodecs) {
            if (anySize && other.codec != codec().codec) continue;
            if (codec().codec == CodecChoice::kAuto && (other.codec == CodecChoice::kRice || other.codec == CodecChoice::kBest))
                continue;
            HfEncodeOptions o;
            o.codec = other.codec;
            o.blockSize = other.blockSize;
            EXPECT_LE(e.payload.size(), encode(f, w, h, o).payload.size()) << other.name;
        }
    }
}

TEST_P(CodecTest, EveryTruncatedPrefixIsRejected) {
    const auto [w, h] = shape();
    const Encoded e = encode(field(), w, h, options());
    for (size_t n = 0; n < e.payload.size(); ++n) {
        // A copy of exactly n bytes, so that ASan sees any read past the prefix.
        std::vector<uint8_t> prefix(e.payload.begin(), e.payload.begin() + n);
        EXPECT_FALSE(validateHeightfield(e.rec, prefix.data(), n, w, h)) << "prefix of " << n << " bytes accepted";
    }
    std::vector<uint8_t> longer = e.payload;
    longer.insert(longer.end(), 4, 0);
    EXPECT_FALSE(validateHeightfield(e.rec, longer.data(), longer.size(), w, h)) << "4 trailing bytes accepted";
}

TEST_P(CodecTest, BitFlipsNeverReadOutOfBounds) {
    const auto [w, h] = shape();
    const Encoded e = encode(field(), w, h, options());
    std::mt19937_64 rng(99);
    uint64_t sink = 0;
    int accepted = 0;
    for (int trial = 0; trial < 48; ++trial) {
        Encoded m = e;
        const int flips = 1 + int(rng() % 3);
        for (int f = 0; f < flips; ++f) {
            const uint64_t bit = rng() % (m.payload.size() * 8 + 64);
            if (bit < m.payload.size() * 8) {
                m.payload[bit / 8] ^= uint8_t(1u << (bit % 8));
            } else {  // the record: codec, param, base
                const uint64_t b = bit - m.payload.size() * 8;
                if (b < 8) m.rec.codec ^= uint8_t(1u << b);
                else if (b < 16) m.rec.param ^= uint8_t(1u << (b - 8));
                else m.rec.base ^= 1u << (b % 32);
            }
        }
        accepted += exercise(m.rec, m.payload, w, h, sink);
    }
    // The untouched payload is still accepted (the loop checked something).
    EXPECT_TRUE(exercise(e.rec, e.payload, w, h, sink));
    RecordProperty("accepted_mutants", accepted);
}

std::string paramName(const ::testing::TestParamInfo<Param>& info) {
    const auto [c, k, s] = info.param;
    return std::string(kCodecs[c].name) + "_" + test::fieldName(kKinds[k]) + "_" + std::to_string(kShapes[s].w) +
           "x" + std::to_string(kShapes[s].h);
}

INSTANTIATE_TEST_SUITE_P(All, CodecTest,
                         ::testing::Combine(::testing::Range(0, int(std::size(kCodecs))),
                                            ::testing::Range(0, int(std::size(kKinds))),
                                            ::testing::Range(0, int(std::size(kShapes)))),
                         paramName);

// Quantisation grids of lossy builds: heights on {k · step < top} ∪ {top} are stored as
// grid indices and come back exactly; off-grid heights fall back to exact codes.
class QuantisedTest : public ::testing::TestWithParam<std::tuple<uint32_t, int>> {};

TEST_P(QuantisedTest, GridIndicesRoundTrip) {
    const auto [step, shapeIndex] = GetParam();
    const auto [w, h] = kShapes[shapeIndex];
    const uint32_t top = 1000;
    auto f = test::makeField(FieldKind::kSmooth, w, h, 5);
    for (uint32_t& v : f) v = std::min(v / step * step, top);
    f[0] = top;
    auto expectExact = [&](const Encoded& q) {
        std::vector<uint32_t> out(f.size());
        ASSERT_TRUE(decodeHeightfield(q.rec, q.payload.data(), q.payload.size(), w, h, out));
        EXPECT_EQ(out, f);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                ASSERT_EQ(heightfieldSample(q.rec, q.payload.data(), w, x, y), f[size_t(y) * w + x]);
            }
    };
    for (uint32_t bs : {4u, 8u, 16u, 4u | 0x100u, 8u | 0x100u, 16u | 0x100u}) {  // 0x100: the Rice codec
        HfEncodeOptions o = blockOptions(bs & 0xFF, step, top);
        if (bs & 0x100u) o.codec = CodecChoice::kRice;
        const Encoded q = encode(f, w, h, o);
        expectExact(q);
        // Grid indices never cost more than the heights themselves, but for the two header
        // words that hold the grid.
        if (q.rec.codec == uint8_t(layout::HfCodec::kBlock)) {
            EXPECT_LE(q.payload.size(), encode(f, w, h, blockOptions(bs)).payload.size() + 4 * detail::kBlockQuantWords);
        }
        for (size_t n = 0; n < q.payload.size(); ++n) {
            std::vector<uint8_t> prefix(q.payload.begin(), q.payload.begin() + n);
            ASSERT_FALSE(validateHeightfield(q.rec, prefix.data(), n, w, h));
        }
    }
    // One height off the grid: stored exactly anyway.
    if (f.size() > 1) {
        f[1] = f[1] + 1 == top ? f[1] + 2 : f[1] + 1;
        expectExact(encode(f, w, h, blockOptions(0, step, top)));
    }
}

INSTANTIATE_TEST_SUITE_P(Steps, QuantisedTest,
                         ::testing::Combine(::testing::Values(3u, 5u, 9u), ::testing::Values(3, 4, 5, 6)));

// The random-access rank of a cell in a partial block is its position in the Morton
// enumeration of the block's cells (the order the encoder writes them in).
TEST(BlockLayout, RankMatchesMortonEnumeration) {
    for (uint32_t p = 2; p <= 4; ++p) {
        const uint32_t B = 1u << p;
        for (uint32_t pw = 1; pw <= B; ++pw)
            for (uint32_t ph = 1; ph <= B; ++ph) {
                uint32_t next = 0;
                for (uint32_t m = 0; m < B * B; ++m) {
                    uint32_t u, v;
                    detail::demorton(m, u, v);
                    ASSERT_EQ(detail::morton(u, v), m);
                    if (u >= pw || v >= ph) continue;
                    ASSERT_EQ(detail::blockRank(u, v, pw, ph, p), next++) << p << " " << pw << "x" << ph;
                }
                ASSERT_EQ(next, pw * ph);
            }
    }
}

// The example of format-spec/codec-block.md, kept forever: the encoder's output for this
// field and block size must not change without a new version of the codec.
TEST(BlockLayout, GoldenPayload) {
    const uint32_t w = 8, h = 6;
    std::vector<uint32_t> f(w * h);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) f[y * w + x] = 1000 + 37 * x + 23 * y + (5 * x + 3 * y) % 3;
    const uint32_t golden[] = {0x000126C9, 0x00000006, 0x00000009, 0x00000002, 0x00100002, 0x0000000C, 0x400D002A,
                               0x00000010, 0xA00E002D, 0xE4152C00, 0x9CEC2F22, 0x00017884, 0x22EE22EE, 0x39040100,
                               0x040100E4, 0x0000E439, 0xC02ACC62, 0x65120094, 0x00B62710, 0x00000000, 0x00000000};
    const Encoded e = encode(f, w, h, blockOptions(4));
    EXPECT_EQ(e.rec.codec, 4);
    EXPECT_EQ(e.rec.param, 2);
    EXPECT_EQ(e.rec.base, 1000u);
    ASSERT_EQ(e.payload.size(), sizeof golden);
    for (size_t i = 0; i < std::size(golden); ++i) EXPECT_EQ(detail::loadLe32(e.payload.data() + 4 * i), golden[i]) << "word " << i;
    EXPECT_EQ(heightfieldSample(e.rec, e.payload.data(), w, 5, 1), 1209u);
    EXPECT_EQ(heightfieldSample(e.rec, e.payload.data(), w, 6, 5), 1337u);
}

TEST(BlockLayout, BoundCoversTheWorstCase) {
    // 32-bit noise needs 32-bit residuals: the largest payloads the block codec makes.
    for (const Shape s : {Shape{1, 1}, Shape{3, 70}, Shape{33, 33}, Shape{200, 5}}) {
        const auto f = test::makeField(FieldKind::kFull32, s.w, s.h, 3);
        for (uint32_t bs : {4u, 8u, 16u}) {
            const Encoded e = encode(f, s.w, s.h, blockOptions(bs));
            EXPECT_LE(e.payload.size(), detail::blockEncodeBound(s.w, s.h, e.rec.param ? e.rec.param : 2));
            EXPECT_LE(e.payload.size(), heightfieldEncodeBound(s.w, s.h));
        }
    }
}

TEST(BlockLayout, RejectsBadArguments) {
    const auto f = test::makeField(FieldKind::kSmooth, 8, 8, 1);
    layout::HeightfieldRecord rec;
    std::vector<uint8_t> out;
    HfEncodeOptions o;
    o.blockSize = 5;
    EXPECT_EQ(encodeHeightfield(f, 8, 8, o, rec, out).code(), ErrorCode::kInvalidArgument);
    o.blockSize = 8;
    EXPECT_EQ(encodeHeightfield(f, 8, 7, o, rec, out).code(), ErrorCode::kInvalidArgument);
    o.quantStep = 0;
    EXPECT_EQ(encodeHeightfield(f, 8, 8, o, rec, out).code(), ErrorCode::kInvalidArgument);
    // A valid payload under a wrong domain or parameter is rejected.
    o = {};
    o.codec = CodecChoice::kBlock;
    ASSERT_TRUE(encodeHeightfield(f, 8, 8, o, rec, out));
    EXPECT_TRUE(validateHeightfield(rec, out.data(), out.size(), 8, 8));
    EXPECT_FALSE(validateHeightfield(rec, out.data(), out.size(), 8, 9));
    EXPECT_FALSE(validateHeightfield(rec, out.data(), out.size(), 16, 8));
    layout::HeightfieldRecord bad = rec;
    bad.param = 5;
    EXPECT_FALSE(validateHeightfield(bad, out.data(), out.size(), 8, 8));
    bad = rec;
    bad.codec = 9;
    EXPECT_EQ(validateHeightfield(bad, out.data(), out.size(), 8, 8).code(), ErrorCode::kUnknownCodec);
}

TEST(BlockLayout, StatsAddUpToThePayload) {
    const auto f = test::makeField(FieldKind::kSmooth, 64, 64, 1);
    for (uint32_t bs : {4u, 8u, 16u}) {
        const Encoded e = encode(f, 64, 64, blockOptions(bs));
        auto st = analyzeHeightfield(e.rec, e.payload.data(), e.payload.size(), 64, 64);
        ASSERT_TRUE(st);
        EXPECT_EQ(st->headerBytes + st->anchorBytes + st->residualBytes + st->guardBytes, e.payload.size());
        EXPECT_EQ(st->blocks, (64 / bs) * (64 / bs));
        EXPECT_GT(st->residualBytes, 0u);
    }
}

}  // namespace
}  // namespace qs
