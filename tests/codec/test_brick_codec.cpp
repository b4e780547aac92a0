// The brick codec (qs/detail/brick_codec.h, format-spec/codec-brick.md): each block mode
// where it should win, random blocks, bricks of every shape round trip and sample in every
// payload layout, the encoder's choice and the size formulas, and every kind of damage to
// a brick payload of each layout is caught by checkBrick.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <array>
#include <cstring>
#include <random>
#include <string>

#include "qs/detail/brick_codec.h"

namespace qs {
namespace {

namespace b4 = qs::detail::brick;

using Block = uint32_t[b4::kBlockVoxels];

struct Coded {
    uint8_t header;
    std::vector<uint8_t> payload;
};

Coded encode(const Block& v, AttrType t) {
    Coded c;
    c.header = b4::encodeBlock(v, t, c.payload);
    EXPECT_EQ(c.payload.size(), b4::sizeTable(t).size[c.header]) << "header 0x" << std::hex << int(c.header);
    c.payload.resize(c.payload.size() + b4::kPadBytes, 0);
    return c;
}

void expectRoundTrip(const Block& v, AttrType t, const Coded& c) {
    uint32_t back[b4::kBlockVoxels];
    b4::decodeBlock(c.header, c.payload.data(), t, back);
    for (uint32_t i = 0; i < b4::kBlockVoxels; ++i) {
        ASSERT_EQ(back[i], v[i]) << "decode, value " << i << ", header 0x" << std::hex << int(c.header);
        ASSERT_EQ(b4::sampleBlock(c.header, c.payload.data(), t, i), v[i]) << "sample, value " << i;
    }
}

class BrickBlockTest : public ::testing::TestWithParam<AttrType> {};

TEST_P(BrickBlockTest, EachModeWinsWhereItShould) {
    const AttrType t = GetParam();
    const uint32_t m = uint32_t(attrMaxValue(t));
    struct Case {
        const char* what;
        b4::Mode mode;
        uint32_t (*value)(uint32_t i, uint32_t max);
    };
    const Case cases[] = {
        {"small constant (inline)", b4::Mode::kConstant, [](uint32_t, uint32_t) { return 5u; }},
        {"large constant", b4::Mode::kConstant, [](uint32_t, uint32_t mx) { return mx; }},
        {"noise", b4::Mode::kMinDelta, [](uint32_t i, uint32_t) { return (i * 37u + 11u) % 13u; }},
        {"plane", b4::Mode::kGradient,
         [](uint32_t i, uint32_t) { return 9u + 3u * (i & 3) + 5u * ((i >> 2) & 3) + 7u * (i >> 4); }},
        {"two layers, boundary at z = 2", b4::Mode::kHaar, [](uint32_t i, uint32_t mx) { return i >> 4 < 2 ? 0u : mx; }},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        Block v;
        for (uint32_t i = 0; i < b4::kBlockVoxels; ++i) v[i] = c.value(i, m);
        const Coded coded = encode(v, t);
        EXPECT_EQ(b4::modeOf(coded.header), c.mode);
        expectRoundTrip(v, t, coded);
    }
    Block small;
    for (uint32_t& x : small) x = 5;
    EXPECT_EQ(encode(small, t).payload.size(), b4::kPadBytes) << "a small constant takes no payload";
}

TEST_P(BrickBlockTest, RandomBlocksRoundTrip) {
    const AttrType t = GetParam();
    const uint64_t m = attrMaxValue(t);
    std::mt19937_64 rng(uint64_t(t) * 1000 + 1);
    std::array<int, 4> used{};
    for (int n = 0; n < 4000; ++n) {
        Block v;
        const int kind = n % 5;
        const uint64_t a = rng() % (m + 1), b = rng() % (m + 1);
        const uint32_t split = uint32_t(rng() % 64);
        const int64_t gx = int64_t(rng() % 9) - 4, gy = int64_t(rng() % 9) - 4, gz = int64_t(rng() % 9) - 4;
        const uint64_t amp = uint64_t(1) << (rng() % (8 * attrBytes(t)));
        for (uint32_t i = 0; i < b4::kBlockVoxels; ++i) {
            int64_t x = 0;
            switch (kind) {
                case 0: x = int64_t(rng() % (m + 1)); break;                  // full-range noise
                case 1: x = int64_t(i < split ? a : b); break;                // two values, any boundary
                case 2:                                                        // plane + small noise
                    x = int64_t(a) + gx * int64_t(i & 3) + gy * int64_t((i >> 2) & 3) + gz * int64_t(i >> 4) +
                        int64_t(rng() % 3);
                    break;
                case 3: x = int64_t(rng() % 2 ? 0 : m); break;                // extremes
                default: x = int64_t(a) + int64_t(rng() % amp); break;        // noise of any amplitude
            }
            v[i] = uint32_t(std::clamp<int64_t>(x, 0, int64_t(m)));
        }
        const Coded c = encode(v, t);
        ++used[size_t(b4::modeOf(c.header))];
        expectRoundTrip(v, t, c);
        if (HasFatalFailure()) return;
    }
    for (int mode = 0; mode < 4; ++mode) EXPECT_GT(used[size_t(mode)], 0) << "mode " << mode << " never chosen";
}

INSTANTIATE_TEST_SUITE_P(Types, BrickBlockTest, ::testing::Values(AttrType::kU8, AttrType::kU16, AttrType::kU32),
                         [](const auto& info) { return std::string(attrTypeName(info.param)); });

// --- bricks ----------------------------------------------------------------------------

struct BrickCase {
    b4::BrickDims dims;
    AttrType type;
    int kind;  // 0 layers, 1 noise, 2 constant, 3 plane, 4 tiles, 5 curved layers
};

// A deterministic test volume: value of voxel (x, y, z).
uint32_t valueAt(const BrickCase& c, uint32_t x, uint32_t y, uint32_t z) {
    const uint64_t m = attrMaxValue(c.type);
    switch (c.kind) {
        case 0: return uint32_t((z * 3 + (x + y) / 5) % 7 * (m / 7));
        case 1: return uint32_t((uint64_t(x) * 2654435761u ^ uint64_t(y) * 40503u ^ uint64_t(z) * 9973u) % (m + 1));
        case 2: return uint32_t(m / 3);
        case 3: return uint32_t(std::min<uint64_t>(m, 5 + 2 * x + 3 * y + z));
        case 5: return uint32_t((z + (x * x + 2 * y * y) / 23) / 3 % 9);  // curved layers
        case 6: return uint32_t((z + (x * 2654435761u ^ y * 40503u) % 29) / 7 % 5 * (m / 5));  // thick strata: runs of 7 along z
        default: return uint32_t(((x & 3) * 5 + (y & 3) * 3 + (z & 3) * 7) % 11 * (m / 11));  // 4 x 4 x 4 tiles
    }
}

std::vector<uint8_t> encodeCase(const BrickCase& c, unsigned threads = 0, uint32_t layouts = b4::kAllLayouts) {
    std::vector<uint8_t> payload;
    const Status st = b4::encodeBrick(
        c.dims, c.type,
        [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[b4::kBlockVoxels]) {
            for (uint32_t i = 0; i < b4::kBlockVoxels; ++i)
                v[i] = valueAt(c, std::min(4 * bx + (i & 3), c.dims.w - 1), std::min(4 * by + ((i >> 2) & 3), c.dims.h - 1),
                               std::min(4 * bz + (i >> 4), c.dims.d - 1));
        },
        threads, payload, layouts);
    EXPECT_TRUE(st) << st.toString();
    return payload;
}

// The largest value of a case's grid.
uint32_t largestOf(const BrickCase& c) {
    uint32_t m = 0;
    for (uint32_t z = 0; z < c.dims.d; ++z)
        for (uint32_t y = 0; y < c.dims.h; ++y)
            for (uint32_t x = 0; x < c.dims.w; ++x) m = std::max(m, valueAt(c, x, y, z));
    return m;
}

class BrickTest : public ::testing::TestWithParam<std::tuple<AttrType, int>> {};

const b4::BrickDims kShapes[] = {{1, 1, 1}, {4, 4, 4}, {5, 3, 9}, {1, 37, 6}, {37, 1, 2}, {33, 29, 19}};

// Every voxel sampled and every block decoded (edges clamped) equal the case's values.
void expectBrickHolds(const BrickCase& c, const std::vector<uint8_t>& p) {
    const b4::BrickDims d = c.dims;
    ASSERT_TRUE(b4::checkBrick(p, d, c.type, "brick"));
    EXPECT_EQ(p.size() % 8, 0u);
    const b4::BrickView view(p.data(), d, c.type);
    EXPECT_EQ(uint32_t(view.layout()), p[9]);
    for (uint32_t z = 0; z < d.d; ++z)
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) ASSERT_EQ(view.sample(x, y, z), valueAt(c, x, y, z)) << x << "," << y << "," << z;
    uint32_t v[b4::kBlockVoxels];
    for (uint32_t bz = 0; bz < d.nbz(); ++bz)
        for (uint32_t by = 0; by < d.nby(); ++by)
            for (uint32_t bx = 0; bx < d.nbx(); ++bx) {
                view.decode(view.blockIndex(bx, by, bz), v);
                for (uint32_t i = 0; i < b4::kBlockVoxels; ++i) {
                    const uint32_t x = 4 * bx + (i & 3), y = 4 * by + ((i >> 2) & 3), z = 4 * bz + (i >> 4);
                    const uint32_t want = valueAt(c, std::min(x, d.w - 1), std::min(y, d.h - 1), std::min(z, d.d - 1));
                    ASSERT_EQ(v[i], want) << "block " << bx << "," << by << "," << bz << " value " << i;
                }
            }
}

TEST_P(BrickTest, EveryShapeRoundTripsAndSamples) {
    const auto [type, kind] = GetParam();
    for (const b4::BrickDims d : kShapes) {
        SCOPED_TRACE(std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d));
        const BrickCase c{d, type, kind};
        const std::vector<uint8_t> p = encodeCase(c);
        expectBrickHolds(c, p);
        EXPECT_EQ(encodeCase(c, 1), p) << "the encoding does not depend on the number of threads";
    }
}

// The storage form (layout 1 at whole bytes): a valid brick of the same voxels whose Bits is
// the values' width rounded up to 8, 16 or 32, and re-encoded (through its whole-byte reader, with
// one worker or all) into exactly the encoder's payload.
TEST_P(BrickTest, StorageFormHoldsTheVoxelsAndReencodesToTheEncodersBytes) {
    const auto [type, kind] = GetParam();
    for (const b4::BrickDims d : kShapes) {
        SCOPED_TRACE(std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d));
        const BrickCase c{d, type, kind};
        const std::vector<uint8_t> p = encodeCase(c);
        const uint32_t maxValue = largestOf(c);
        const b4::BrickView view(p.data(), d, type);
        EXPECT_EQ(b4::largestValue(view), maxValue);
        std::vector<uint8_t> stored;
        ASSERT_TRUE(b4::encodeStoredBrick(view, stored));
        const uint32_t width = uint32_t(std::bit_width(maxValue));
        EXPECT_EQ(stored[9], uint8_t(b4::PayloadLayout::kPacked));
        EXPECT_EQ(stored[10], width == 0 ? 0 : width <= 8 ? 8 : width <= 16 ? 16 : 32) << "max value " << maxValue;
        EXPECT_EQ(b4::isStoredForm(stored.data()), maxValue != 0);
        expectBrickHolds(c, stored);
        if (HasFatalFailure()) return;
        const b4::BrickView sv(stored.data(), d, type);
        EXPECT_EQ(b4::largestValue(sv), maxValue);
        for (const unsigned threads : {0u, 1u}) {
            std::vector<uint8_t> again;
            ASSERT_TRUE(b4::reencodeBrick(sv, threads, again));
            EXPECT_EQ(again, p) << threads << " threads";
        }
    }
}

// Each layout on its own: bit-exact, and of the size its formula gives (computed here from
// the values: the widest value for packed, the distinct blocks for the dictionary).
TEST_P(BrickTest, EveryLayoutRoundTripsAtItsExactSize) {
    const auto [type, kind] = GetParam();
    for (const b4::BrickDims d : kShapes) {
        SCOPED_TRACE(std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d));
        const BrickCase c{d, type, kind};
        const uint32_t maxValue = largestOf(c);
        std::vector<std::vector<uint8_t>> distinct;  // header byte + payload of each distinct block
        uint64_t blockData = 0, entryData = 0;
        for (uint32_t bz = 0; bz < d.nbz(); ++bz)
            for (uint32_t by = 0; by < d.nby(); ++by)
                for (uint32_t bx = 0; bx < d.nbx(); ++bx) {
                    Block v;
                    for (uint32_t i = 0; i < b4::kBlockVoxels; ++i)
                        v[i] = valueAt(c, std::min(4 * bx + (i & 3), d.w - 1), std::min(4 * by + ((i >> 2) & 3), d.h - 1),
                                       std::min(4 * bz + (i >> 4), d.d - 1));
                    std::vector<uint8_t> code(1);
                    code[0] = b4::encodeBlock(v, type, code);
                    blockData += code.size() - 1;
                    if (std::find(distinct.begin(), distinct.end(), code) == distinct.end()) {
                        entryData += code.size();
                        distinct.push_back(std::move(code));
                    }
                }
        const uint32_t bits = maxValue ? 32u - uint32_t(__builtin_clz(maxValue)) : 0u;
        // Column runs: every column's runs counted here.
        uint64_t runs = 0;
        uint32_t mostRuns = 0;
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                uint32_t n = 1;
                for (uint32_t z = 1; z < d.d; ++z) n += valueAt(c, x, y, z) != valueAt(c, x, y, z - 1);
                runs += n, mostRuns = std::max(mostRuns, n);
            }
        const b4::RunsLayout rl = b4::runsLayoutFor(d, bits, uint32_t(std::bit_width(mostRuns)), runs);
        EXPECT_EQ(rl.total, (((16 + (uint64_t(d.w) * d.h * rl.countBits + 7) / 8 + 7) / 8 * 8 +
                              ((uint64_t(d.w) * d.h + 15) / 16 + 1) * 4 + 7) / 8 * 8 +
                                 (runs * (bits + uint32_t(std::bit_width(d.d - 1))) + 7) / 8 + 8 + 7) / 8 * 8);
        const uint64_t expected[b4::kLayoutCount] = {b4::layoutFor(d, blockData).total, b4::packedSize(d, bits),
                                                     b4::dictionaryLayoutFor(d, distinct.size(), entryData).total, rl.total};
        EXPECT_EQ(b4::packedSize(d, bits), (16 + (uint64_t(d.w) * d.h * d.d * bits + 7) / 8 + 8 + 7) / 8 * 8);
        std::vector<uint8_t> forced[b4::kLayoutCount];
        for (uint32_t layout = 0; layout < b4::kLayoutCount; ++layout) {
            SCOPED_TRACE("layout " + std::to_string(layout));
            forced[layout] = encodeCase(c, 0, 1u << layout);
            ASSERT_EQ(forced[layout][9], layout);
            EXPECT_EQ(forced[layout].size(), expected[layout]);
            if (layout == 1) {
                EXPECT_EQ(forced[layout][10], bits);
            } else if (layout == 2) {
                EXPECT_EQ(forced[layout][12] | forced[layout][13] << 8, int(distinct.size()));
            } else if (layout == 3) {
                EXPECT_EQ(forced[layout][10], bits);
                EXPECT_EQ(forced[layout][11], uint32_t(std::bit_width(d.d - 1)));
                EXPECT_EQ(forced[layout][12], uint32_t(std::bit_width(mostRuns)));
                // The columns' runs given directly (as the builder gives them) make the same bytes.
                const b4::ColumnGather columns = [&](uint32_t x, uint32_t y, std::vector<b4::Run>& out) {
                    out.clear();
                    for (uint32_t z = 0; z < d.d; ++z) {
                        const uint32_t v = valueAt(c, x, y, z);
                        if (!out.empty() && out.back().value == v) out.back().lastZ = z;
                        else out.push_back({v, z});
                    }
                };
                for (const unsigned threads : {0u, 1u, 3u}) {
                    std::vector<uint8_t> direct;
                    ASSERT_TRUE(b4::encodeBrick(d, c.type, [](uint32_t, uint32_t, uint32_t, uint32_t (&)[b4::kBlockVoxels]) {},
                                                threads, direct, 1u << layout, &columns));
                    EXPECT_EQ(direct, forced[layout]) << threads << " threads (the runs are written in row chunks)";
                }
            }
            expectBrickHolds(c, forced[layout]);
            if (HasFatalFailure()) return;
            EXPECT_EQ(encodeCase(c, 1, 1u << layout), forced[layout]) << "the encoding does not depend on the number of threads";
        }
        // The encoder's choice: the smallest, ties to the lower layout number.
        uint32_t best = 0;
        for (uint32_t layout = 1; layout < b4::kLayoutCount; ++layout)
            if (expected[layout] < expected[best]) best = layout;
        EXPECT_EQ(encodeCase(c), forced[best]);
        // Encoded in every layout, it reports what each layout alone gives.
        std::array<uint64_t, b4::kLayoutCount> sizes{};
        std::vector<uint8_t> all;
        ASSERT_TRUE(b4::encodeBrick(
            d, c.type,
            [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t (&v)[b4::kBlockVoxels]) {
                for (uint32_t i = 0; i < b4::kBlockVoxels; ++i)
                    v[i] = valueAt(c, std::min(4 * bx + (i & 3), d.w - 1), std::min(4 * by + ((i >> 2) & 3), d.h - 1),
                                   std::min(4 * bz + (i >> 4), d.d - 1));
            },
            0, all, b4::kAllLayouts, nullptr, &sizes));
        EXPECT_EQ(all, forced[best]);
        for (uint32_t layout = 0; layout < b4::kLayoutCount; ++layout)
            EXPECT_EQ(sizes[layout], forced[layout].size()) << "layout " << layout;
    }
}

std::string brickCaseName(const ::testing::TestParamInfo<std::tuple<AttrType, int>>& info) {
    static const char* const kKinds[] = {"layers", "noise", "constant", "plane", "tiles", "curved", "strata"};
    return std::string(attrTypeName(std::get<0>(info.param))) + "_" + kKinds[std::get<1>(info.param)];
}

INSTANTIATE_TEST_SUITE_P(TypesKinds, BrickTest,
                         ::testing::Combine(::testing::Values(AttrType::kU8, AttrType::kU16, AttrType::kU32),
                                            ::testing::Values(0, 1, 2, 3, 4, 5, 6)),
                         brickCaseName);

// Each layout wins where it should.
TEST(Brick, EachLayoutWinsWhereItShould) {
    const b4::BrickDims d{33, 29, 19};
    EXPECT_EQ(encodeCase({d, AttrType::kU8, 3}, 0, 0b1011)[9], 0) << "a plane, but for the dictionary: the block codes";
    EXPECT_EQ(encodeCase({d, AttrType::kU8, 5})[9], 3) << "curved layers, runs of 3 along z: column runs";
    EXPECT_EQ(encodeCase({d, AttrType::kU16, 5}, 0, 7)[9], 1)
        << "the same in u16 without column runs: packed at 4 bits beats min delta's 16-bit Min";
    EXPECT_EQ(encodeCase({d, AttrType::kU8, 0})[9], 2) << "layers repeating along x and y: the dictionary";
    EXPECT_EQ(encodeCase({d, AttrType::kU32, 2}).size(), 40u) << "a constant brick: one entry, no indices";
    EXPECT_EQ(encodeCase({d, AttrType::kU8, 1})[9], 1) << "noise over every value: packed";
    EXPECT_EQ(encodeCase({d, AttrType::kU16, 4})[9], 2) << "repeated tiles: the dictionary";
    EXPECT_EQ(encodeCase({d, AttrType::kU8, 6})[9], 3) << "thick strata, runs of 7 along z: column runs";
    EXPECT_EQ(encodeCase({d, AttrType::kU32, 6})[9], 3) << "the same in u32";
    // A packed u8 noise brick costs one byte a voxel and 24 bytes more, at most.
    EXPECT_LE(encodeCase({d, AttrType::kU8, 1}).size(), uint64_t(d.w) * d.h * d.d + 24 + 7);
}

// A payload with exactly one defect, and the code checkBrick must give.
struct Damage {
    const char* what;
    ErrorCode code;
    std::vector<uint8_t> payload;
};

// Each damaged payload fails with its code, its message naming the brick and an offset;
// and every proper prefix of the good one is truncated.
void expectDefectsCaught(const std::vector<uint8_t>& good, const BrickCase& c, const std::vector<Damage>& cases) {
    ASSERT_TRUE(b4::checkBrick(good, c.dims, c.type, "brick"));
    for (const Damage& d : cases) {
        const Status st = b4::checkBrick(d.payload, c.dims, c.type, "brick 7");
        EXPECT_EQ(st.code(), d.code) << d.what << ": " << st.toString();
        EXPECT_NE(st.message().find("brick 7, offset "), std::string::npos) << d.what << ": " << st.toString();
    }
    for (size_t n = 0; n < good.size(); ++n) {
        const Status st = b4::checkBrick(std::span(good).first(n), c.dims, c.type, "brick");
        ASSERT_EQ(st.code(), ErrorCode::kTruncated) << "prefix " << n << ": " << st.toString();
    }
}

TEST(Brick, EveryDefectIsCaught) {
    const BrickCase c{{13, 11, 10}, AttrType::kU8, 0};
    const std::vector<uint8_t> good = encodeCase(c, 0, b4::kBlocksOnly);
    ASSERT_TRUE(b4::checkBrick(good, c.dims, c.type, "brick"));
    const b4::Layout l = b4::layoutFor(c.dims, 0);
    ASSERT_EQ(l.offsetBytes, 4u);
    auto with = [&](size_t at, uint64_t value, size_t size) {
        std::vector<uint8_t> p = good;
        std::memcpy(p.data() + at, &value, size);
        return p;
    };
    std::vector<Damage> cases = {
        {"Num_Blocks one too many", ErrorCode::kCorrupt, with(0, l.blocks + 1, 8)},
        {"Offset_Bytes 5", ErrorCode::kCorrupt, with(8, 5, 1)},
        {"a reserved byte", ErrorCode::kCorrupt, with(12, 1, 1)},
        {"Layout 3", ErrorCode::kCorrupt, with(9, 3, 1)},
        {"header 0x40 (min delta, k = 0)", ErrorCode::kCorrupt, with(l.headers, 0x40, 1)},
        {"header 0x7F (min delta, k = 63 > 8A)", ErrorCode::kCorrupt, with(l.headers + 1, 0x7F, 1)},
        {"a header that changes the data size", ErrorCode::kCorrupt, with(l.headers, 0x3F, 1)},
        {"Group_Offsets[1] wrong", ErrorCode::kCorrupt, with(l.groupOffsets + 4, 0x00FFFFFF, 4)},
        {"Block_Data_Size past the payload", ErrorCode::kTruncated, with(l.groupOffsets + 4 * l.groups, 1u << 30, 4)},
        {"a non-zero guard byte", ErrorCode::kCorrupt, with(good.size() - 1, 1, 1)},
        {"one byte more", ErrorCode::kCorrupt, [&] { auto p = good; p.push_back(0); return p; }()},
    };
    if (l.groupOffsets > l.headers + l.blocks)
        cases.push_back({"padding after Headers", ErrorCode::kCorrupt, with(l.headers + l.blocks, 1, 1)});
    expectDefectsCaught(good, c, cases);
    // Offset_Bytes 8 reads the offsets at another width: rejected, with whichever check
    // the misread values fail first. Another shape or type is caught too.
    EXPECT_FALSE(b4::checkBrick(with(8, 8, 1), c.dims, c.type, "brick"));
    EXPECT_FALSE(b4::checkBrick(good, {13, 11, 13}, c.type, "brick"));
    EXPECT_FALSE(b4::checkBrick(good, c.dims, AttrType::kU16, "brick"));
}

// Bit field [pos, pos + k) of a bit array (k <= 57).
uint64_t readField(const uint8_t* p, uint64_t pos, uint32_t k) {
    uint64_t v = 0;
    for (uint32_t i = 0; i < k; ++i) v |= uint64_t((p[(pos + i) / 8] >> ((pos + i) % 8)) & 1) << i;
    return v;
}

std::vector<uint8_t> patched(std::vector<uint8_t> p, size_t at, uint64_t value, size_t size) {
    std::memcpy(p.data() + at, &value, size);
    return p;
}

TEST(Brick, EveryPackedDefectIsCaught) {
    const BrickCase c{{13, 11, 9}, AttrType::kU8, 5};  // 1287 voxels at 3 bits: 3 bits after the last
    const std::vector<uint8_t> good = encodeCase(c, 0, 1u << 1);
    ASSERT_EQ(good[9], 1);
    ASSERT_EQ(good[10], 3);
    const size_t valuesEnd = 16 + 1287 * 3 / 8;  // the byte that holds the last value
    expectDefectsCaught(good, c,
                        {
                            {"Offset_Bytes 4 in a packed brick", ErrorCode::kCorrupt, patched(good, 8, 4, 1)},
                            {"Bits 9 > 8A", ErrorCode::kCorrupt, patched(good, 10, 9, 1)},
                            {"Bits 2: the payload is longer than its values", ErrorCode::kCorrupt, patched(good, 10, 2, 1)},
                            {"Bits 4: the payload is shorter than its values", ErrorCode::kTruncated, patched(good, 10, 4, 1)},
                            {"a reserved byte", ErrorCode::kCorrupt, patched(good, 11, 1, 1)},
                            {"a bit after the last value", ErrorCode::kCorrupt, patched(good, valuesEnd, good[valuesEnd] | 0x80, 1)},
                            {"a non-zero guard byte", ErrorCode::kCorrupt, patched(good, good.size() - 1, 1, 1)},
                            {"Layout 0 over packed values", ErrorCode::kCorrupt, patched(good, 9, 0, 1)},
                            {"one byte more", ErrorCode::kCorrupt, [&] { auto p = good; p.push_back(0); return p; }()},
                        });
}

TEST(Brick, EveryDictionaryDefectIsCaught) {
    const BrickCase c{{13, 11, 9}, AttrType::kU8, 4};  // 4 x 4 x 4 tiles: a few distinct blocks
    const std::vector<uint8_t> good = encodeCase(c, 0, 1u << 2);
    ASSERT_EQ(good[9], 2);
    uint32_t entries = 0;
    std::memcpy(&entries, good.data() + 12, 4);
    ASSERT_GE(entries, 2u);
    const b4::DictionaryLayout l = b4::dictionaryLayoutFor(c.dims, entries, 0);
    ASSERT_EQ(good[10], l.indexBits);
    const uint64_t indexEnd = 16 + (l.blocks * l.indexBits + 7) / 8;
    std::vector<Damage> cases = {
        {"Offset_Bytes 5", ErrorCode::kCorrupt, patched(good, 8, 5, 1)},
        {"Index_Bits one more", ErrorCode::kCorrupt, patched(good, 10, l.indexBits + 1, 1)},
        {"a reserved byte", ErrorCode::kCorrupt, patched(good, 11, 1, 1)},
        {"Num_Entries 0", ErrorCode::kCorrupt, patched(good, 12, 0, 4)},
        {"Num_Entries above Num_Blocks", ErrorCode::kCorrupt, patched(good, 12, l.blocks + 1, 4)},
        {"block 0 names entry 1 (not in order of first use)", ErrorCode::kCorrupt, patched(good, 16, good[16] | 1, 1)},
        {"Entry_Offsets[1] one more", ErrorCode::kCorrupt, patched(good, l.entryOffsets + 4, good[l.entryOffsets + 4] + 1u, 1)},
        {"entry 0's header 0x40 (min delta, k = 0)", ErrorCode::kCorrupt, patched(good, l.data, 0x40, 1)},
        {"Entry_Data_Size past the payload", ErrorCode::kTruncated, patched(good, l.entryOffsets + 4 * entries, 1u << 30, 4)},
        {"a non-zero guard byte", ErrorCode::kCorrupt, patched(good, good.size() - 1, 1, 1)},
        {"one byte more", ErrorCode::kCorrupt, [&] { auto p = good; p.push_back(0); return p; }()},
    };
    if ((l.blocks * l.indexBits) % 8)
        cases.push_back({"a bit after the last index", ErrorCode::kCorrupt, patched(good, indexEnd - 1, good[indexEnd - 1] | 0x80, 1)});
    if (l.entryOffsets > indexEnd)
        cases.push_back({"padding after Indices", ErrorCode::kCorrupt, patched(good, indexEnd, 1, 1)});
    // The last entry is never named: every index to entry 0.
    std::vector<uint8_t> unused = good;
    std::fill(unused.begin() + 16, unused.begin() + long(indexEnd), 0);
    cases.push_back({"an entry no block names", ErrorCode::kCorrupt, unused});
    expectDefectsCaught(good, c, cases);
}

// Bits [pos, pos + k) of a bit array set to v.
std::vector<uint8_t> patchedBits(std::vector<uint8_t> p, size_t start, uint64_t pos, uint32_t k, uint64_t v) {
    for (uint32_t i = 0; i < k; ++i) {
        uint8_t& byte = p[start + (pos + i) / 8];
        const uint8_t bit = uint8_t(1u << ((pos + i) % 8));
        byte = ((v >> i) & 1) ? uint8_t(byte | bit) : uint8_t(byte & ~bit);
    }
    return p;
}

TEST(Brick, EveryColumnRunsDefectIsCaught) {
    const BrickCase c{{13, 11, 20}, AttrType::kU8, 6};  // thick strata: 2 to 4 runs a column
    const std::vector<uint8_t> good = encodeCase(c, 0, 1u << 3);
    ASSERT_EQ(good[9], 3);
    const uint32_t valueBits = good[10], topBits = good[11], countBits = good[12];
    ASSERT_EQ(topBits, 5u);
    const b4::RunsLayout l0 = b4::runsLayoutFor(c.dims, valueBits, countBits, 0);
    uint32_t runs = 0;
    std::memcpy(&runs, good.data() + l0.groupOffsets + 4 * l0.groups, 4);
    const b4::RunsLayout l = b4::runsLayoutFor(c.dims, valueBits, countBits, runs);
    ASSERT_EQ(good.size(), l.total);
    const uint32_t runBits = valueBits + topBits;
    auto count = [&](uint64_t col) { return uint32_t(readField(good.data() + l.counts, col * countBits, countBits)); };
    ASSERT_GE(count(0), 2u) << "column 0 needs two runs";
    const uint64_t run0 = readField(good.data() + l.data, 0, runBits);
    const uint64_t countEnd = 16 + (l.columns * countBits + 7) / 8;
    std::vector<Damage> cases = {
        {"Offset_Bytes 5", ErrorCode::kCorrupt, patched(good, 8, 5, 1)},
        {"Value_Bits 9", ErrorCode::kCorrupt, patched(good, 10, 9, 1)},
        {"Top_Bits one more", ErrorCode::kCorrupt, patched(good, 11, topBits + 1, 1)},
        {"Count_Bits 0", ErrorCode::kCorrupt, patched(good, 12, 0, 1)},
        {"a reserved byte", ErrorCode::kCorrupt, patched(good, 13, 1, 1)},
        {"Group_Offsets[1] one more", ErrorCode::kCorrupt, patched(good, l.groupOffsets + 4, good[l.groupOffsets + 4] + 1u, 1)},
        {"column 0 has no run", ErrorCode::kCorrupt, patchedBits(good, l.counts, 0, countBits, 0)},
        {"column 0 has one run more", ErrorCode::kCorrupt, patchedBits(good, l.counts, 0, countBits, count(0) + 1)},
        {"Num_Runs past the payload", ErrorCode::kTruncated, patched(good, l.groupOffsets + 4 * l.groups, 13 * 11 * 20, 4)},
        {"Num_Runs above the voxels", ErrorCode::kCorrupt, patched(good, l.groupOffsets + 4 * l.groups, 13 * 11 * 20 + 1, 4)},
        {"run 0 ends at the top (run 1 no higher)", ErrorCode::kCorrupt,
         patchedBits(good, l.data, valueBits, topBits, c.dims.d - 1)},
        {"run 1 has run 0's value", ErrorCode::kCorrupt, patchedBits(good, l.data, runBits, valueBits, run0 & ((1u << valueBits) - 1))},
        {"the last run of column 0 ends below the top", ErrorCode::kCorrupt,
         patchedBits(good, l.data, uint64_t(count(0) - 1) * runBits + valueBits, topBits, c.dims.d - 2)},
        {"a non-zero guard byte", ErrorCode::kCorrupt, patched(good, good.size() - 1, 1, 1)},
        {"one byte more", ErrorCode::kCorrupt, [&] { auto p = good; p.push_back(0); return p; }()},
    };
    if ((l.columns * countBits) % 8)
        cases.push_back({"a bit after the last count", ErrorCode::kCorrupt, patched(good, countEnd - 1, good[countEnd - 1] | 0x80, 1)});
    if ((uint64_t(runs) * runBits) % 8) {
        const uint64_t end = l.data + (uint64_t(runs) * runBits + 7) / 8;
        cases.push_back({"a bit after the last run", ErrorCode::kCorrupt, patched(good, end - 1, good[end - 1] | 0x80, 1)});
    }
    expectDefectsCaught(good, c, cases);
}

// Under a check that passes, any header bytes decode inside the payload: every header
// byte valid for the type, in every block, with the data sizes fixed up to match.
TEST(Brick, AnyValidHeadersDecodeInBounds) {
    for (const AttrType t : {AttrType::kU8, AttrType::kU16, AttrType::kU32}) {
        const b4::BrickDims d{8, 4, 4};  // two blocks, one group
        const b4::SizeTable& sizes = b4::sizeTable(t);
        for (uint32_t h = 0; h < 256; ++h) {
            if (sizes.size[h] == b4::kInvalidSize) continue;
            const uint64_t dataSize = 2 * uint64_t(sizes.size[h]);
            const b4::Layout l = b4::layoutFor(d, dataSize);
            std::vector<uint8_t> p(l.total, 0xA5);
            std::memset(p.data(), 0, l.data);
            const uint64_t blocks = 2;
            std::memcpy(p.data(), &blocks, 8);
            p[8] = 4;
            p[l.headers] = p[l.headers + 1] = uint8_t(h);
            const uint32_t ds = uint32_t(dataSize);
            std::memcpy(p.data() + l.groupOffsets + 4, &ds, 4);
            std::fill(p.begin() + long(l.data + dataSize), p.end(), 0);
            ASSERT_TRUE(b4::checkBrick(p, d, t, "brick")) << "header " << h;
            const b4::BrickView view(p.data(), d, t);
            uint32_t v[b4::kBlockVoxels];
            view.decode(1, v);  // under ASan: no read past the payload
            EXPECT_EQ(view.sample(7, 3, 3), v[63]);
        }
    }
}

}  // namespace

}  // namespace qs
