// The OpenGL ray casters against the CPU reference (tests/render's fixtures: every
// dataset family at a small scale and u16 / u32 volumes; the five standard views in both
// modes, layers hidden, opacities overridden, a clip box, the eye inside), built without
// and with brick leaves (format 1.1: the brick pool), the dense GL baseline against the
// QuadStack GL ray caster, and shader compile errors.
//
// Tolerance. The shaders evaluate the CPU's float expressions in the same order, but a
// GLSL implementation need not round division, sqrt, exp2 and log2 as IEEE does (the
// spec allows 2.5 ULP for division and 3 ULP for exp2). So a plane crossing can differ by
// an ULP, which moves a run end by ~1e-6 of the ray length, and at an edge or a corner it
// can let a ray see the neighbouring voxel. Hence: depth within kDepthTol (relative),
// colour within kColourTol per channel, on all but kMaxOffFraction of the pixels of a frame.
// Mesa llvmpipe divides and takes square roots as IEEE does (LLVM's fdiv and sqrt), so
// there every pixel is held to the tolerance (maxOffPixels).
//
// Mesa llvmpipe ends every loop of a shader invocation once all its loops together have
// run 65535 iterations (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS). The QuadStack GL ray
// caster is resumable — each dispatch takes a ray a bounded number of steps, rays left
// unfinished are dispatched again — so long rays (battery, composite mode: thousands of
// thin intervals along one ray) are held to the same tolerance as every other, on
// llvmpipe too; and any step budget gives the same image bit for bit.
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "file_model.h"
#include "qs/detail/brick_codec.h"
#include "qs/gl/context.h"
#include "qs/gl/program.h"
#include "qs/gl/raycaster.h"
#include "render_fixtures.h"

namespace qs::test {
namespace {

constexpr float kColourTol = 2.0f / 255.0f;
constexpr float kDepthTol = 1e-4f;       // relative to the depth
constexpr double kMaxOffFraction = 0.005;  // of the pixels of a frame, where division is not IEEE

gl::Context& context() {
    static std::unique_ptr<gl::Context> ctx = [] {
        auto c = gl::Context::createHeadless();
        if (!c) ADD_FAILURE() << c.status().message();
        return c ? std::move(*c) : nullptr;
    }();
    if (!ctx) throw std::runtime_error("no GL context");
    return *ctx;
}

// The sweep over every family builds without brick leaves, so that it tests the stack
// traversal everywhere; GlBrickMatch renders the default builds, with bricks.
BuildOptions noBricks() {
    BuildOptions o;
    o.brickLeaves = false;
    return o;
}

struct GlCase {
    QuadStack qs;
    std::unique_ptr<QuadStackRenderer> cpu;
    std::unique_ptr<gl::QuadStackGl> quadstack;
    std::unique_ptr<gl::DenseGl> dense;
};

const GlCase& glCase(const std::string& name) {
    context();  // first: the context outlives the cache (static destruction runs in reverse)
    static std::map<std::string, std::unique_ptr<GlCase>> cache;
    auto& slot = cache[name];
    if (slot) return *slot;
    slot = std::make_unique<GlCase>();
    const RenderCase& c = renderCase(name);
    slot->qs = buildQuadStack(c.volume.view(), noBricks()).value();
    slot->cpu = std::make_unique<QuadStackRenderer>(QuadStackRenderer::create(slot->qs).value());
    auto q = gl::QuadStackGl::create(slot->qs, slot->cpu->mipmaps());
    EXPECT_TRUE(q) << q.status().message();
    if (q) slot->quadstack = std::move(*q);
    auto d = gl::DenseGl::create(c.volume.view());
    EXPECT_TRUE(d) << d.status().message();
    if (d) slot->dense = std::move(*d);
    return *slot;
}

// Pixels of a frame of n that may differ beyond the tolerance: none on llvmpipe.
double maxOffPixels(size_t n) {
    return context().description().find("llvmpipe") != std::string::npos ? 0.0 : kMaxOffFraction * double(n);
}

// Expects `got` within the tolerance of `want` (colour per channel, depth relative) on
// all but maxOffPixels of its pixels; `what` names the comparison in the message. Returns
// the pixels beyond the tolerance.
uint64_t expectTolerant(const Image& got, const Image& want, const std::string& what) {
    const ImageDiff o = compareImages(got, want, kColourTol, kDepthTol, true);
    EXPECT_LE(double(o.pixels), maxOffPixels(want.depth.size()))
        << what << " in " << o.pixels << " pixels, first at " << o.first;
    return o.pixels;
}

class GlMatch : public ::testing::TestWithParam<std::string> {};

// Renders every variant of case c (width × height) on the CPU and on g's QuadStack GL
// caster and expects them within the tolerance; returns the pixels the CPU shows
// something in, over all variants.
uint64_t expectQuadStackGlEqualsCpu(const RenderCase& c, const GlCase& g, uint32_t width, uint32_t height) {
    uint64_t shown = 0, off = 0;
    for (const RenderVariant& v : renderVariants(c, width, height)) {
        auto want = g.cpu->render(v.settings);
        auto got = g.quadstack->render(v.settings);
        EXPECT_TRUE(want) << want.status().message();
        EXPECT_TRUE(got) << got.status().message();
        if (!want || !got) break;
        off += expectTolerant(*got, *want, c.name + ", " + v.label + ": GL differs from the CPU");
        for (float z : want->depth) shown += std::isfinite(z);
    }
    ::testing::Test::RecordProperty("off_pixels", std::to_string(off));
    return shown;
}

// The resumable traversal: a tiny step budget (many dispatches per frame, rays resumed at
// every kind of stop: region, column, piece and brick voxel starts) gives the default
// budget's image bit for bit, at 48 × 32. Returns the most dispatches a frame took.
uint32_t expectStepBudgetKeepsTheImage(const RenderCase& c, gl::QuadStackGl& caster) {
    uint32_t most = 0;
    for (const RenderVariant& v : renderVariants(c, 48, 32)) {
        caster.setStepsPerDispatch(gl::QuadStackGl::kStepsPerDispatch);
        auto a = caster.render(v.settings);
        caster.setStepsPerDispatch(24);
        auto b = caster.render(v.settings);
        most = std::max(most, caster.lastDispatches());
        caster.setStepsPerDispatch(gl::QuadStackGl::kStepsPerDispatch);
        EXPECT_TRUE(a) << a.status().message();
        EXPECT_TRUE(b) << b.status().message();
        if (!a || !b) break;
        EXPECT_EQ(a->rgba, b->rgba) << c.name << ", " << v.label;
        EXPECT_EQ(std::memcmp(a->depth.data(), b->depth.data(), a->depth.size() * sizeof(float)), 0)
            << c.name << ", " << v.label;
    }
    ::testing::Test::RecordProperty("dispatches", std::to_string(most));
    return most;
}

TEST_P(GlMatch, QuadStackGlEqualsCpu) {
    const GlCase& g = glCase(GetParam());
    ASSERT_TRUE(g.quadstack);
    const uint64_t shown = expectQuadStackGlEqualsCpu(renderCase(GetParam()), g, 96, 64);
    if (GetParam() != "noise") {
        EXPECT_GT(shown, 0u);
    }
}

TEST_P(GlMatch, DenseGlEqualsQuadStackGl) {
    const GlCase& g = glCase(GetParam());
    ASSERT_TRUE(g.quadstack && g.dense);
    for (const RenderVariant& v : renderVariants(renderCase(GetParam()))) {
        auto a = g.quadstack->render(v.settings);
        auto b = g.dense->render(v.settings);
        ASSERT_TRUE(a) << a.status().message();
        ASSERT_TRUE(b) << b.status().message();
        expectTolerant(*a, *b, GetParam() + ", " + v.label + ": dense GL differs from QuadStack GL");
    }
}

TEST_P(GlMatch, StepBudgetDoesNotChangeTheImage) {
    const GlCase& g = glCase(GetParam());
    ASSERT_TRUE(g.quadstack);
    const uint32_t most = expectStepBudgetKeepsTheImage(renderCase(GetParam()), *g.quadstack);
    if (GetParam() != "noise" && GetParam() != "constant") {
        EXPECT_GT(most, 2u) << "the small budget should stop rays";
    }
}

// Rays long enough to run past llvmpipe's loop limit in one invocation: the battery family
// at 256 × 256 columns, composite mode, where 2–5 % of the rays of view 0 did before
// the traversal was resumable. They take several dispatches and equal the CPU's.
TEST(GlLongRays, BatteryCompositeEqualsCpu) {
    context();
    gen::GenParams p;
    p.family = "battery";
    p.scale = 0.5;
    p.seed = 3;
    const Volume v = gen::generate(p).value();
    const QuadStack q = buildQuadStack(v.view(), noBricks()).value();
    const QuadStackRenderer cpu = QuadStackRenderer::create(q).value();
    auto caster = gl::QuadStackGl::create(q, cpu.mipmaps());
    ASSERT_TRUE(caster) << caster.status().message();
    const gen::FamilyInfo info = gen::familyInfo(p.family).value();
    RenderSettings s;
    s.width = 48;
    s.height = 27;
    s.mode = RenderMode::kComposite;
    s.tf = TransferFunction::fromAttributes(info.attributes, info.nodata);
    s.camera = standardView(v.dims(), 0).value();
    auto want = cpu.render(s);
    auto got = (*caster)->render(s);
    ASSERT_TRUE(want) << want.status().message();
    ASSERT_TRUE(got) << got.status().message();
    expectTolerant(*got, *want, "GL differs from the CPU");
    EXPECT_GT((*caster)->lastDispatches(), 1u);
    RecordProperty("dispatches", std::to_string((*caster)->lastDispatches()));
}

// Every height of every heightfield through the shader's heightfieldSample (all codecs,
// edge blocks, quantised fields) against the CPU's.
TEST_P(GlMatch, HeightfieldSamplesEqualCpu) {
    const GlCase& g = glCase(GetParam());
    const QuadStackSections& sec = g.qs.sections();
    // The domain of each record: the rectangle of a node that references it, at its depth.
    const uint64_t records = g.qs.heightfieldCount();
    std::vector<layout::Rect> domain(records, layout::Rect{0, 0, 0, 0});
    struct Item {
        layout::Rect rect;
        uint32_t node;
        uint32_t depth;
    };
    std::vector<Item> todo = {{{0, 0, g.qs.dims().w, g.qs.dims().h}, 0, 0}};
    while (!todo.empty()) {
        const Item it = todo.back();
        todo.pop_back();
        for (uint32_t i = sec.nodes[it.node].firstInterval; i < sec.nodes[it.node + 1].firstInterval; ++i) {
            const uint32_t t = sec.intervals[i].top;
            if (!(t & layout::kInlineTop) && sec.heightfields[t].depth == it.depth) domain[t] = it.rect;
        }
        if (const uint32_t c = sec.nodes[it.node].firstChild)
            for (uint32_t k = 0; k < layout::childCount(it.rect); ++k)
                todo.push_back({layout::childRect(it.rect, k), c + k, it.depth + 1});
    }
    std::vector<uint32_t> queries, want;  // record, w, lx, ly
    for (uint32_t r = 0; r < records && queries.size() < 4 * 200000; ++r) {
        const layout::Rect& d = domain[r];
        const auto& rec = sec.heightfields[r];
        for (uint32_t y = 0; y < d.h; ++y)
            for (uint32_t x = 0; x < d.w; ++x) {
                queries.insert(queries.end(), {r, d.w, x, y});
                want.push_back(heightfieldSample(rec, sec.heightfieldData.data() + rec.offset, d.w, x, y));
            }
    }
    if (want.empty()) GTEST_SKIP() << "no heightfields";
    const gl::ShaderSource probe{"probe.comp", R"(
layout(std430, binding = 6) readonly buffer Queries { uvec4 query[]; };
layout(std430, binding = 7) writeonly buffer Heights { uint height[]; };
void main() {
    const uint i = gl_WorkGroupID.x * 64u + gl_LocalInvocationIndex;  // common.glsl: 8 × 8 groups
    if (i >= uint(query.length())) return;
    const uvec4 q = query[i];
    height[i] = heightfieldSample(hfRecord[q.x], q.y, q.z, q.w);
}
)"};
    const std::vector<gl::ShaderSource> src = {gl::embeddedShader("common.glsl").value(),
                                               gl::embeddedShader("heightfield.glsl").value(), probe};
    auto prog = gl::compileCompute(src);
    ASSERT_TRUE(prog) << prog.status().message();
    GLuint b[4];
    glCreateBuffers(4, b);
    std::vector<uint8_t> data(sec.heightfieldData.begin(), sec.heightfieldData.end());
    data.resize(data.size() + 16, 0);
    glNamedBufferStorage(b[0], GLsizeiptr(sec.heightfields.size_bytes()), sec.heightfields.data(), 0);
    glNamedBufferStorage(b[1], GLsizeiptr(data.size()), data.data(), 0);
    glNamedBufferStorage(b[2], GLsizeiptr(queries.size() * 4), queries.data(), 0);
    glNamedBufferStorage(b[3], GLsizeiptr(want.size() * 4), nullptr, GL_MAP_READ_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, b[0]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, b[1]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, b[2]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, b[3]);
    glUseProgram(prog->id());
    glDispatchCompute(GLuint((want.size() + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<uint32_t> got(want.size());
    glGetNamedBufferSubData(b[3], 0, GLsizeiptr(got.size() * 4), got.data());
    glDeleteBuffers(4, b);
    uint64_t wrong = 0;
    for (size_t i = 0; i < want.size(); ++i)
        if (got[i] != want[i] && wrong++ < 5) {
            const auto& rec = sec.heightfields[queries[4 * i]];
            ADD_FAILURE() << "record " << queries[4 * i] << " (codec " << int(rec.codec) << ", param " << int(rec.param)
                          << ", " << queries[4 * i + 1] << " wide) at (" << queries[4 * i + 2] << ", "
                          << queries[4 * i + 3] << "): GL " << got[i] << ", CPU " << want[i];
        }
    EXPECT_EQ(wrong, 0u) << "of " << want.size() << " samples";
}

INSTANTIATE_TEST_SUITE_P(Cases, GlMatch, ::testing::ValuesIn(renderCaseNames()), renderCaseTestName);

// Wide planes. The GL ray caster takes dimensions below 2^31 (its plane crossings are
// int): the 2^32 - 1 wide vector is refused with kLimitExceeded, and the same tree with
// the largest width it takes, 2^31 - 1, renders as on the CPU on both sides of the root's
// split plane x = ceil(w / 2) = 2^30 (childRect and descend in quadstack.comp; positions
// up to 2^31 in floorGuess, which clamped them to 10^9 before).
TEST(GlLimits, WidestPlanes) {
    context();
    const std::string path = std::string(QS_VECTOR_DIR) + "/wide_4294967295x1x2_u8.qs";
    const QuadStack wide = readFile(path).value();
    const QuadStackRenderer wideCpu = QuadStackRenderer::create(wide).value();
    auto refused = gl::QuadStackGl::create(wide, wideCpu.mipmaps());
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.status().code(), ErrorCode::kLimitExceeded);
    EXPECT_NE(refused.status().message().find("below 2^31"), std::string::npos) << refused.status().message();

    std::ifstream f(path, std::ios::binary);
    vectors::FileModel m = vectors::parseModel(vectors::Bytes(std::istreambuf_iterator<char>(f), {}));
    vectors::wr32(m.header, vectors::kOffWidth, 0x7FFFFFFFu);
    const QuadStack q = readMemory(vectors::emit(m)).value();
    const QuadStackRenderer cpu = QuadStackRenderer::create(q).value();
    auto caster = gl::QuadStackGl::create(q, cpu.mipmaps());
    ASSERT_TRUE(caster) << caster.status().message();
    RenderSettings s;
    s.width = 32, s.height = 16;
    s.tf.set(1, {{1, 0, 0}, 1.0f, true});
    s.tf.set(2, {{0, 1, 0}, 1.0f, true});
    for (const double x : {1073741824.0 - 512, 1073741824.0 + 512}) {
        s.camera.eye = {x, -8, 1};
        s.camera.target = {x, 1, 1};
        auto want = cpu.render(s);
        auto got = (*caster)->render(s);
        ASSERT_TRUE(want) << want.status().message();
        ASSERT_TRUE(got) << got.status().message();
        expectTolerant(*got, *want, "eye x " + std::to_string(x) + ": GL differs from the CPU");
        const test::HalfHits h = test::halfHits(*got, x < 1073741824.0);
        EXPECT_GT(h.hits, s.width * s.height / 4u) << "eye x " << x;
        EXPECT_EQ(h.wrong, 0u) << "eye x " << x;
    }
}

// Brick intervals (format 1.1, Brick_Intervals), rendered from the brick pool: the
// families whose default build has bricks (battery, magnetic, noise, checker), a noise
// block in a layered u16 volume with more than 256 palette entries (2-byte pool indices)
// and a u32 volume of 41^3 distinct values (4-byte indices). The sweep of variants of
// GlMatch at 64 × 48: five views in both modes, layers hidden, opacities overridden, a
// clip box, the eye inside.
struct BrickCase {
    RenderCase source;
    GlCase gl;
};

const BrickCase& brickCase(const std::string& name) {
    context();
    static std::map<std::string, std::unique_ptr<BrickCase>> cache;
    auto& slot = cache[name];
    if (slot) return *slot;
    slot = std::make_unique<BrickCase>();
    slot->source = brickRenderCase(name);
    GlCase& g = slot->gl;
    g.qs = buildQuadStack(slot->source.volume.view()).value();
    g.cpu = std::make_unique<QuadStackRenderer>(QuadStackRenderer::create(g.qs).value());
    auto q = gl::QuadStackGl::create(g.qs, g.cpu->mipmaps());
    EXPECT_TRUE(q) << q.status().message();
    if (q) g.quadstack = std::move(*q);
    return *slot;
}

class GlBrickMatch : public ::testing::TestWithParam<std::string> {};

TEST_P(GlBrickMatch, QuadStackGlEqualsCpu) {
    const BrickCase& c = brickCase(GetParam());
    ASSERT_GT(c.gl.qs.brickCount(), 0u) << "the default build should choose brick leaves here";
    ASSERT_TRUE(c.gl.quadstack);
    EXPECT_GT(expectQuadStackGlEqualsCpu(c.source, c.gl, 64, 48), 0u);
}

// Rays stopped on the budget inside a brick's voxel march resume at the next voxel.
TEST_P(GlBrickMatch, StepBudgetDoesNotChangeTheImage) {
    const BrickCase& c = brickCase(GetParam());
    ASSERT_TRUE(c.gl.quadstack);
    EXPECT_GT(expectStepBudgetKeepsTheImage(c.source, *c.gl.quadstack), 2u) << "the small budget should stop rays";
}

// The pool holds every brick voxel once, at the narrowest index width for the palette.
TEST_P(GlBrickMatch, PoolHoldsEveryBrickVoxel) {
    const BrickCase& c = brickCase(GetParam());
    ASSERT_GT(c.gl.qs.brickCount(), 0u);
    ASSERT_TRUE(c.gl.quadstack);
    const QuadStackSections& s = c.gl.qs.sections();
    const std::vector<layout::Rect> rects = c.gl.qs.nodeRects();
    uint64_t voxels = 0;
    for (uint64_t n = 0; n < c.gl.qs.nodeCount(); ++n)
        for (uint32_t i = s.nodes[n].firstInterval; i < s.nodes[n + 1].firstInterval; ++i)
            if (layout::isBrickAttr(s.intervals[i].attr))
                voxels += uint64_t(rects[n].w) * rects[n].h * s.bricks[s.intervals[i].attr - layout::kBrickAttr].depth;
    const uint64_t palette = s.palette.size();
    const uint64_t indexBytes = palette <= 256 ? 1 : palette <= 65536 ? 2 : 4;
    if (GetParam() == "mixed_u16") {
        EXPECT_EQ(indexBytes, 2u);
    } else if (GetParam() == "distinct_u32") {
        EXPECT_EQ(indexBytes, 4u);
    }
    EXPECT_EQ(c.gl.quadstack->brickPoolBytes(), (voxels * indexBytes + 3) / 4 * 4);
    EXPECT_GE(c.gl.quadstack->deviceBytes(), c.gl.quadstack->brickPoolBytes());
    RecordProperty("pool_bytes", std::to_string(c.gl.quadstack->brickPoolBytes()));
}

INSTANTIATE_TEST_SUITE_P(Cases, GlBrickMatch, ::testing::ValuesIn(kBrickCaseNames), renderCaseTestName);

// Bricks that pass the structural checks but not the invariant (§15.3, I4) render as on
// the CPU, which skips a voxel outside its brick's z range or whose index is outside the
// palette: a brick moved one voxel up (columns reach below it), and a u16 brick of a
// 40-entry palette re-coded with indices from 1000 (the pool widens to 2-byte indices to
// keep them apart from the palette's).
QuadStack withBricks(const QuadStack& q, std::vector<layout::BrickRecord> records, std::vector<uint8_t> data) {
    const QuadStackSections& s = q.sections();
    QuadStack out = QuadStack::fromArrays(
        q.desc(), {s.nodes.begin(), s.nodes.end()}, {s.intervals.begin(), s.intervals.end()},
        {s.heightfields.begin(), s.heightfields.end()}, {s.heightfieldData.begin(), s.heightfieldData.end()},
        {s.palette.begin(), s.palette.end()});
    out.setBricks(std::move(records), std::move(data));
    return out;
}

TEST(GlBricks, DamagedBricksRenderAsOnTheCpu) {
    namespace bc = qs::detail::brick;
    context();
    // A noise block in a layered u8 volume: its brick, one voxel higher.
    LayeredParams p;
    p.dims = {45, 33, 29};
    p.seed = 13;
    RenderCase high{"brick moved up", makeLayered(p), TransferFunction::fromAttributes({}, std::nullopt)};
    std::mt19937 rng(5);
    for (uint32_t z = 0; z < 22; ++z)
        for (uint32_t y = 2; y < 22; ++y)
            for (uint32_t x = 0; x < 28; ++x) high.volume.set((uint64_t(z) * p.dims.h + y) * p.dims.w + x, 10 + rng() % 40);
    const QuadStack built = buildQuadStack(high.volume.view()).value();
    ASSERT_GT(built.brickCount(), 0u);
    std::vector<layout::BrickRecord> moved(built.sections().bricks.begin(), built.sections().bricks.end());
    for (size_t k = 0; k + 1 < moved.size(); ++k)
        if (moved[k].z0 + moved[k].depth < p.dims.d) ++moved[k].z0;
    GlCase a;
    a.qs = withBricks(built, moved, {built.sections().brickData.begin(), built.sections().brickData.end()});

    // u16 noise of 40 values: one brick over the volume, re-coded with indices >= 1000.
    RenderCase wide{"indices outside the palette", makeNoise({24, 20, 16}, AttrType::kU16, 40, 9),
                    TransferFunction::fromAttributes({}, std::nullopt)};
    const QuadStack noise = buildQuadStack(wide.volume.view()).value();
    ASSERT_EQ(noise.brickCount(), 1u);
    ASSERT_EQ(noise.nodeCount(), 1u) << "the root is the brick leaf";
    const Dims d = wide.volume.dims();
    const bc::BrickDims dims{d.w, d.h, noise.sections().bricks[0].depth};
    const bc::BrickView view(noise.sections().brickData.data(), dims, AttrType::kU16);
    std::vector<uint8_t> payload;
    ASSERT_TRUE(bc::encodeBrick(
        dims, AttrType::kU16,
        [&](uint32_t bx, uint32_t by, uint32_t bz, uint32_t(&v)[bc::kBlockVoxels]) {
            for (uint32_t i = 0; i < bc::kBlockVoxels; ++i) {
                const uint32_t x = std::min(4 * bx + (i & 3), d.w - 1), y = std::min(4 * by + ((i >> 2) & 3), d.h - 1);
                const uint32_t z = std::min(4 * bz + (i >> 4), dims.d - 1);
                v[i] = (x + 2 * y + 3 * z) % 5 == 0 ? 1000 + x : view.sample(x, y, z);
            }
        },
        1, payload));
    GlCase b;
    b.qs = withBricks(noise, {{0, dims.d, 0}, {0, 0, payload.size()}}, payload);

    for (auto [c, g] : {std::pair{&high, &a}, std::pair{&wide, &b}}) {
        SCOPED_TRACE(c->name);
        ASSERT_TRUE(validateStructure(g->qs)) << validateStructure(g->qs).message();
        EXPECT_EQ(validateInvariant(g->qs).code(), ErrorCode::kInvariantViolation);
        g->cpu = std::make_unique<QuadStackRenderer>(QuadStackRenderer::create(g->qs).value());
        auto q = gl::QuadStackGl::create(g->qs, g->cpu->mipmaps());
        ASSERT_TRUE(q) << q.status().message();
        g->quadstack = std::move(*q);
        EXPECT_GT(expectQuadStackGlEqualsCpu(*c, *g, 64, 48), 0u);
    }
    EXPECT_EQ(b.quadstack->brickPoolBytes(), d.voxels() * 2) << "2-byte indices for indices from 1000";
}

// A brick pool above GL_MAX_SHADER_STORAGE_BLOCK_SIZE is refused before anything is
// decoded, with a message that names the pool and the limit: one constant brick (a small
// payload) over a plane just large enough, where the GL's limit is small enough to exceed
// in a test (llvmpipe: 128 MiB).
TEST(GlBricks, PoolAboveTheStorageLimitIsRefused) {
    namespace bc = qs::detail::brick;
    context();
    GLint64 limit = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &limit);
    if (limit > (GLint64(1) << 30)) GTEST_SKIP() << "GL_MAX_SHADER_STORAGE_BLOCK_SIZE is " << limit;
    RecordProperty("limit_bytes", std::to_string(limit));
    const QuadStack noise = buildQuadStack(makeNoise({16, 16, 64}, AttrType::kU8, 40, 3).view()).value();
    ASSERT_EQ(noise.nodeCount(), 1u) << "the root is the brick leaf";
    const uint32_t side = (uint32_t(std::sqrt(double(limit) / 64.0)) + 4) & ~3u;  // side² × 64 > limit
    const bc::BrickDims dims{side, side, 64};
    std::vector<uint8_t> payload;
    ASSERT_TRUE(bc::encodeBrick(
        dims, AttrType::kU8, [](uint32_t, uint32_t, uint32_t, uint32_t(&v)[bc::kBlockVoxels]) { std::fill_n(v, 64, 1u); },
        0, payload));
    VolumeDesc desc = noise.desc();
    desc.dims = {side, side, 64};
    const QuadStackSections& s = noise.sections();
    QuadStack big = QuadStack::fromArrays(desc, {s.nodes.begin(), s.nodes.end()}, {s.intervals.begin(), s.intervals.end()},
                                          {s.heightfields.begin(), s.heightfields.end()}, {}, {s.palette.begin(), s.palette.end()});
    big.setBricks({{0, 64, 0}, {0, 0, payload.size()}}, payload);
    ASSERT_TRUE(validateStructure(big)) << validateStructure(big).message();
    const QuadStackRenderer cpu = QuadStackRenderer::create(big).value();
    auto caster = gl::QuadStackGl::create(big, cpu.mipmaps());
    ASSERT_FALSE(caster);
    EXPECT_EQ(caster.status().code(), ErrorCode::kLimitExceeded);
    const std::string m = caster.status().message();
    EXPECT_NE(m.find("brick pool of 1 bricks and " + std::to_string(dims.blocks() * 64) + " voxels"), std::string::npos) << m;
    EXPECT_NE(m.find("GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + std::to_string(limit) + " bytes)"), std::string::npos) << m;
}

TEST(GlShaders, BrokenShaderFailsWithTheCompilersMessage) {
    context();
    const gl::ShaderSource common = gl::embeddedShader("common.glsl").value();
    const gl::ShaderSource broken{"broken.comp", "void main() {\n    float x = 1.0;\n    x = undefinedFunction(x);\n}\n"};
    const std::vector<gl::ShaderSource> sources = {common, broken};
    auto p = gl::compileCompute(sources);
    ASSERT_FALSE(p);
    EXPECT_EQ(p.status().code(), ErrorCode::kInvalidArgument);
    const std::string m = p.status().message();
    EXPECT_NE(m.find("broken.comp:3"), std::string::npos) << m;  // the file and line of the error
    EXPECT_NE(m.find("undefinedFunction"), std::string::npos) << m;  // the compiler's own words
}

TEST(GlShaders, EmbeddedShadersCompile) {
    context();
    for (const auto& names : std::vector<std::vector<std::string>>{{"common.glsl", "heightfield.glsl", "quadstack.comp"},
                                                                   {"common.glsl", "dense.comp"}}) {
        auto p = gl::compileEmbedded(names);
        EXPECT_TRUE(p) << p.status().message();
    }
    EXPECT_FALSE(gl::embeddedShader("missing.comp"));
}

TEST(GlContext, DescribesItself) {
    const std::string& d = context().description();
    EXPECT_NE(d.find("4."), std::string::npos) << d;
    EXPECT_FALSE(gl::parsePlatform("wayland"));
}

}  // namespace
}  // namespace qs::test
