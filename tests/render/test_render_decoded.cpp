// The QuadStack ray caster's decoded copies (RendererOptions::decodedBytes): heightfields
// decoded into raw16 / raw32 fields and bricks into palette indices change how a height or
// a voxel is read, never which; the shown extent (RendererOptions::shownExtentBytes) only skips
// what holds nothing shown. The image rendered from the payloads as stored, with only the
// heightfields decoded, with everything decoded and without the shown extent is the dense
// DDA's, bit for bit,
// on every case of the rendering tests and on the brick cases (1-, 2- and 4-byte pool
// indices), over the whole sweep of views, modes, hidden layers, opacities and clip boxes.
#include <gtest/gtest.h>

#include "qs/detail/decoded.h"
#include "render_fixtures.h"

namespace qs::test {
namespace {

struct Renderers {
    QuadStack q;
    std::vector<std::pair<std::string, QuadStackRenderer>> casters;
};

Renderers renderersOf(const Volume& v) {
    Renderers r;
    r.q = buildQuadStack(v.view()).value();
    RendererOptions stored, heightfields, all, noExtent;
    stored.decodedBytes = 0;
    noExtent.shownExtentBytes = 0;
    noExtent.threads = 2;
    heightfields.decodedBytes = detail::decodedHeightfieldBytes(r.q);
    stored.threads = heightfields.threads = all.threads = 2;
    r.casters.emplace_back("stored", QuadStackRenderer::create(r.q, stored).value());
    r.casters.emplace_back("heightfields decoded", QuadStackRenderer::create(r.q, heightfields).value());
    r.casters.emplace_back("all decoded", QuadStackRenderer::create(r.q, all).value());
    r.casters.emplace_back("without the shown extent", QuadStackRenderer::create(r.q, noExtent).value());
    return r;
}

bool hasCodedHeightfields(const QuadStack& q) {
    const auto& hfs = q.sections().heightfields;
    for (size_t i = 0; i + 1 < hfs.size(); ++i)
        if (hfs[i].codec == uint8_t(layout::HfCodec::kBlock) || hfs[i].codec == uint8_t(layout::HfCodec::kRice))
            return true;
    return false;
}

// Renders the sweep with every caster against dense; returns the pixels that show something.
uint64_t expectEveryCasterEqualsDense(const RenderCase& c, const Renderers& r) {
    const std::unique_ptr<convert::Representation> dense = convert::makeRepresentation("dense").value();
    EXPECT_TRUE(dense->build(c.volume));
    uint64_t shown = 0;
    for (const RenderVariant& v : renderVariants(c, 64, 48)) {
        auto want = dense->render(v.settings);
        EXPECT_TRUE(want) << want.status().message();
        if (!want) return shown;
        for (float z : want->image.depth) shown += std::isfinite(z);
        for (const auto& [label, caster] : r.casters) {
            auto got = caster.render(v.settings);
            EXPECT_TRUE(got) << got.status().message();
            if (!got) continue;
            const ImageDiff d = compareImages(*got, want->image, 0.0f, 0.0f);
            EXPECT_EQ(d.pixels, 0u) << c.name << ", " << v.label << ", " << label << ": " << d.pixels
                                    << " pixels differ from dense, first at " << d.first;
        }
    }
    return shown;
}

class RenderDecoded : public ::testing::TestWithParam<std::string> {};

TEST_P(RenderDecoded, StoredAndDecodedEqualDense) {
    const RenderCase& c = renderCase(GetParam());
    const Renderers r = renderersOf(c.volume);
    EXPECT_EQ(r.casters[0].second.decodedHeightfieldBytes() + r.casters[0].second.decodedBrickBytes(), 0u);
    EXPECT_EQ(r.casters[1].second.decodedBrickBytes(), 0u);
    if (hasCodedHeightfields(r.q)) {
        EXPECT_EQ(r.casters[1].second.decodedHeightfieldBytes(), detail::decodedHeightfieldBytes(r.q));
        EXPECT_EQ(r.casters[2].second.decodedHeightfieldBytes(), detail::decodedHeightfieldBytes(r.q));
    }
    if (r.q.brickCount()) {
        EXPECT_GT(r.casters[2].second.decodedBrickBytes(), 0u);
    }
    const uint64_t shown = expectEveryCasterEqualsDense(c, r);
    if (GetParam() != "noise") {
        EXPECT_GT(shown, 0u);
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, RenderDecoded, ::testing::ValuesIn(renderCaseNames()), renderCaseTestName);

class RenderDecodedBricks : public ::testing::TestWithParam<std::string> {};

// Bricks decoded at 1, 2 and 4 bytes an index (8-bit palettes, mixed_u16, distinct_u32).
TEST_P(RenderDecodedBricks, StoredAndDecodedEqualDense) {
    const RenderCase c = brickRenderCase(GetParam());
    const Renderers r = renderersOf(c.volume);
    ASSERT_GT(r.q.brickCount(), 0u) << "the default build should choose brick leaves here";
    const uint64_t palette = r.q.sections().palette.size();
    const uint64_t indexBytes = palette <= 256 ? 1 : palette <= 65536 ? 2 : 4;
    uint64_t voxels = 0;
    const std::vector<layout::Rect> rects = detail::brickRects(r.q);
    for (uint64_t b = 0; b < r.q.brickCount(); ++b) voxels += rects[b].area() * r.q.sections().bricks[b].depth;
    EXPECT_EQ(r.casters[2].second.decodedBrickBytes(), voxels * indexBytes + r.q.brickCount() * sizeof(uint64_t));
    if (GetParam() == "mixed_u16") EXPECT_EQ(indexBytes, 2u);
    if (GetParam() == "distinct_u32") EXPECT_EQ(indexBytes, 4u);
    EXPECT_GT(expectEveryCasterEqualsDense(c, r), 0u);
}

INSTANTIATE_TEST_SUITE_P(Cases, RenderDecodedBricks, ::testing::ValuesIn(kBrickCaseNames), renderCaseTestName);

// A budget below what the copies need leaves them out; the renderer holds nothing decoded.
TEST(RenderDecoded, BudgetBelowTheCopiesDecodesNothing) {
    const RenderCase& c = renderCase("terrain1");
    const QuadStack q = buildQuadStack(c.volume.view()).value();
    ASSERT_TRUE(hasCodedHeightfields(q));
    RendererOptions o;
    o.decodedBytes = detail::decodedHeightfieldBytes(q) - 1;
    const QuadStackRenderer r = QuadStackRenderer::create(q, o).value();
    EXPECT_EQ(r.decodedHeightfieldBytes(), 0u);
    EXPECT_EQ(r.ownedBytes(), r.ownedMipmapBytes() + r.decodedBrickBytes());
}

}  // namespace
}  // namespace qs::test

namespace qs::test {
namespace {

// The shown extent is built at the first render and rebuilt for another set of shown
// values; every value hidden leaves nothing to draw, as the dense DDA says.
TEST(RenderShownExtent, BuiltAtTheFirstRenderAndPerShownSet) {
    const RenderCase& c = renderCase("terrain2");
    const QuadStack q = buildQuadStack(c.volume.view()).value();
    RendererOptions off;
    off.shownExtentBytes = 0;
    const QuadStackRenderer with = QuadStackRenderer::create(q).value();
    const QuadStackRenderer without = QuadStackRenderer::create(q, off).value();
    EXPECT_EQ(with.envelopeBytes(), 0u);
    RenderSettings s;
    s.width = 48, s.height = 32, s.threads = 1;
    s.tf = c.tf;
    s.camera = standardView(c.volume.dims(), 2).value();
    ASSERT_TRUE(with.render(s));
    ASSERT_TRUE(without.render(s));
    const uint64_t columns = uint64_t(q.dims().w) * q.dims().h;
    EXPECT_GE(with.envelopeBytes(), 4 * columns);
    EXPECT_EQ(without.envelopeBytes(), 0u);
    for (uint32_t v : q.sections().palette) s.tf.hide(v);
    const auto blank = with.render(s);
    ASSERT_TRUE(blank);
    for (float z : blank->depth) EXPECT_TRUE(std::isinf(z));
    const auto dense = renderRepresentation("terrain2", "dense").render(s);
    ASSERT_TRUE(dense);
    EXPECT_EQ(compareImages(*blank, dense->image, 0.0f, 0.0f).pixels, 0u);
}

}  // namespace
}  // namespace qs::test

namespace qs::test {
namespace {

// A depth of 2^16 and more keeps the extent in 32-bit halves: a tall, narrow volume whose
// layer boundaries lie above z = 65535 (hidden air, a shown layer between two
// heightfields, a shown base below). Views of the layer from around and below, and both
// modes, equal dense.
TEST(RenderShownExtent, DepthBeyond16BitsEqualsDense) {
    constexpr uint32_t W = 6, H = 5, D = 66000;
    Volume v = Volume::create({{W, H, D}, AttrType::kU8, std::nullopt}).value();
    for (uint32_t y = 0; y < H; ++y)
        for (uint32_t x = 0; x < W; ++x) {
            const uint32_t mid = 65540 + 3 * x + 2 * y, top = 65600 + 7 * x + 5 * y;
            for (uint32_t z = 0; z < D; ++z) v.set(x, y, z, z < 100 ? 1 : z < mid ? 0 : z < top ? 2 : 0);
        }
    const QuadStack q = buildQuadStack(v.view()).value();
    const QuadStackRenderer caster = QuadStackRenderer::create(q).value();
    const std::unique_ptr<convert::Representation> dense = convert::makeRepresentation("dense").value();
    ASSERT_TRUE(dense->build(v));
    uint64_t shown = 0;
    const std::array<std::array<double, 3>, 5> eyes = {{{40, 30, 65620}, {-20, 25, 65590}, {3, -30, 65700},
                                                        {50, -40, 65500}, {3.2, 2.6, 65000}}};
    for (uint32_t view = 0; view < eyes.size(); ++view)
        for (RenderMode mode : {RenderMode::kSurface, RenderMode::kComposite}) {
            RenderSettings s;
            s.width = 24, s.height = 32, s.threads = 1, s.mode = mode;
            s.tf = TransferFunction::fromAttributes({}, std::nullopt);
            s.tf.hide(0);
            if (mode == RenderMode::kComposite) ASSERT_TRUE(s.tf.setOpacity(2, 0.05f));
            s.camera.eye = eyes[view];
            s.camera.target = {3, 2.5, 65580};
            const auto want = dense->render(s);
            const auto got = caster.render(s);
            ASSERT_TRUE(want && got);
            for (float z : want->image.depth) shown += std::isfinite(z);
            EXPECT_EQ(compareImages(*got, want->image, 0.0f, 0.0f).pixels, 0u) << "view " << view;
        }
    EXPECT_GT(shown, 0u);
    EXPECT_GE(caster.envelopeBytes(), 8u * W * H);
}

}  // namespace
}  // namespace qs::test
