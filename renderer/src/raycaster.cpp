// QuadStack GL — the ray casters' host side: uploads, per-frame uniforms, dispatch and
// readback. The image formation is qs/render.h; the camera frame and the transfer
// function texels are computed by the same inline code the CPU ray casters use
// (qs/detail/render_kernel.h), so the shaders start from the CPU's numbers.
#include "qs/gl/raycaster.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <unordered_map>
#include <vector>

#include "qs/codec.h"
#include "qs/detail/brick_codec.h"
#include "qs/detail/decoded.h"
#include "qs/detail/render_kernel.h"
#include "qs/gl/context.h"
#include "qs/inspect.h"
#include "qs/gl/program.h"

namespace qs::gl {

namespace {

namespace kr = qs::detail::render;

// The shaders sample the codecs of format 1.0 (heightfield.glsl). Records of the Rice
// codec (codec 5) are transcoded at upload into the block codec with the same block size:
// the directory keeps every record's index and depth, only codecs and offsets change, so
// the tree, the gstacks and the MIPS section upload unchanged.
struct UploadHeightfields {
    std::vector<layout::HeightfieldRecord> directory;
    std::vector<uint8_t> data;
};

Expected<std::optional<UploadHeightfields>> transcodeRice(const QuadStack& q) {
    const QuadStackSections& s = q.sections();
    bool any = false;
    for (const auto& r : s.heightfields) any |= r.codec == uint8_t(layout::HfCodec::kRice);
    if (!any) return std::optional<UploadHeightfields>();
    const std::vector<layout::Rect> domains = heightfieldDomains(q);
    UploadHeightfields u;
    u.directory.assign(s.heightfields.begin(), s.heightfields.end());
    std::vector<uint32_t> heights;
    for (size_t i = 0; i + 1 < u.directory.size(); ++i) {
        const layout::HeightfieldRecord& rec = s.heightfields[i];
        const uint64_t size = s.heightfields[i + 1].offset - rec.offset;
        const uint8_t* payload = s.heightfieldData.data() + rec.offset;
        if (rec.codec != uint8_t(layout::HfCodec::kRice) || !domains[i].w) {
            u.directory[i].offset = u.data.size();
            u.data.insert(u.data.end(), payload, payload + size);
            continue;
        }
        const layout::Rect& d = domains[i];
        heights.resize(size_t(d.area()));
        QS_RETURN_IF_ERROR(decodeHeightfield(rec, payload, size, d.w, d.h, heights));
        HfEncodeOptions o;
        o.codec = CodecChoice::kBlock;
        o.blockSize = 1u << rec.param;
        layout::HeightfieldRecord out{};
        QS_RETURN_IF_ERROR(encodeHeightfield(heights, d.w, d.h, o, out, u.data));
        out.depth = rec.depth;
        u.directory[i] = out;
    }
    u.directory.back().offset = u.data.size();
    return std::optional<UploadHeightfields>(std::move(u));
}

std::string bytesText(uint64_t n) { return std::to_string(n) + " bytes"; }

Status glStatus(const std::string& what) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) return Status::ok();
    if (e == GL_OUT_OF_MEMORY) return {ErrorCode::kOutOfMemory, what + ": GL_OUT_OF_MEMORY"};
    return {ErrorCode::kUnsupported, what + ": GL error 0x" + [e] {
                char b[16];
                std::snprintf(b, sizeof b, "%04X", e);
                return std::string(b);
            }()};
}

// kLimitExceeded naming the section when `bytes` is above GL_MAX_SHADER_STORAGE_BLOCK_SIZE.
Status checkStorageLimit(const char* section, uint64_t bytes) {
    GLint64 limit = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &limit);
    if (bytes <= uint64_t(limit)) return Status::ok();
    return {ErrorCode::kLimitExceeded, std::string("the ") + section + " (" + bytesText(bytes) +
                                           ") exceeds GL_MAX_SHADER_STORAGE_BLOCK_SIZE (" + bytesText(uint64_t(limit)) +
                                           ") of " + currentRendererString()};
}

// A shader storage buffer holding `bytes` bytes of `data` (at least 16 bytes: GL buffers
// cannot be empty). kLimitExceeded naming the section when it is above the GL limit.
Expected<GLuint> storageBuffer(const char* section, const void* data, uint64_t bytes) {
    QS_RETURN_IF_ERROR(checkStorageLimit(section, bytes));
    std::vector<uint8_t> pad;
    if (bytes < 16) {
        pad.assign(16, 0);
        if (bytes) std::memcpy(pad.data(), data, bytes);
        data = pad.data();
    }
    GLuint b = 0;
    glCreateBuffers(1, &b);
    glNamedBufferStorage(b, GLsizeiptr(std::max<uint64_t>(bytes, 16)), data, 0);
    const Status s = glStatus(std::string("uploading the ") + section + " (" + bytesText(bytes) + ")");
    if (!s) {
        glDeleteBuffers(1, &b);
        return s;
    }
    return b;
}

std::vector<float> flatten(const std::vector<kr::TfTexel>& t) {
    std::vector<float> out(std::max<size_t>(t.size(), 1) * 4, 0.0f);
    for (size_t i = 0; i < t.size(); ++i) {
        for (int c = 0; c < 3; ++c) out[4 * i + c] = t[i].rgb[c];
        out[4 * i + 3] = t[i].k;
    }
    return out;
}

// The brick pool (GigaVoxels-style, Crassin et al. 2009): the voxels of every brick
// interval decoded at upload through libqs's brick codec into one buffer of palette
// indices, so the shaders read a brick voxel with one load and never see the payload
// layout (format-spec/codec-brick.md). Per brick a table row of two uvec4: pool offset
// (indices), w, h, depth; z0, rectangle x0, y0, 0. Bricks are stored x fastest, then y,
// then z; indices are indexBytes wide (1, 2 or 4: the narrowest that holds every stored
// index), packed little-endian into 32-bit words.
struct BrickPool {
    std::vector<uint32_t> table;
    std::vector<uint32_t> words;
    uint32_t indexBytes = 1;
    uint64_t voxels = 0;
    uint64_t bytes() const { return voxels * indexBytes; }
};

uint32_t indexBytesFor(uint32_t maxIndex) { return maxIndex < 256u ? 1 : maxIndex < 65536u ? 2 : 4; }

// Builds the pool of q's bricks (empty without bricks). kLimitExceeded, before decoding,
// when the pool would exceed GL_MAX_SHADER_STORAGE_BLOCK_SIZE or 2^32 indices.
Expected<BrickPool> makeBrickPool(const QuadStack& q) {
    BrickPool pool;
    const uint64_t count = q.brickCount();
    if (!count) return pool;
    const QuadStackSections& s = q.sections();
    const std::vector<layout::Rect> rects = detail::brickRects(q);
    for (uint64_t b = 0; b < count; ++b) pool.voxels += uint64_t(rects[b].w) * rects[b].h * s.bricks[b].depth;
    const std::string what = "brick pool of " + std::to_string(count) + " bricks and " + std::to_string(pool.voxels) + " voxels";
    if (pool.voxels > UINT32_MAX)
        return {ErrorCode::kLimitExceeded, "the " + what + " exceeds the 2^32 indices the GL ray caster addresses"};
    // Valid files hold indices below the palette's size; the first pass finds the largest
    // index, so that a file that fails only full validation (§10, I4) keeps its
    // out-of-palette indices distinct (the shader skips them, as the CPU does).
    std::vector<uint32_t> voxels;
    uint32_t maxIndex = s.palette.empty() ? 0 : uint32_t(s.palette.size() - 1);
    QS_RETURN_IF_ERROR(checkStorageLimit(what.c_str(), pool.voxels * indexBytesFor(maxIndex)));
    for (uint64_t b = 0; b < count; ++b) maxIndex = std::max(maxIndex, detail::largestBrickIndex(q, b, rects[b]));
    pool.indexBytes = indexBytesFor(maxIndex);
    QS_RETURN_IF_ERROR(checkStorageLimit(what.c_str(), pool.bytes()));
    pool.words.assign(size_t((pool.bytes() + 3) / 4), 0u);
    pool.table.reserve(size_t(8 * count));
    const uint32_t perWord = 4 / pool.indexBytes, bits = 8 * pool.indexBytes;
    uint64_t at = 0;
    for (uint64_t b = 0; b < count; ++b) {
        const layout::Rect& r = rects[b];
        const layout::BrickRecord& rec = s.bricks[b];
        pool.table.insert(pool.table.end(), {uint32_t(at), r.w, r.h, rec.depth, rec.z0, r.x0, r.y0, 0u});
        detail::decodeBrick(q, b, r, false, voxels);
        for (uint32_t v : voxels) {
            pool.words[size_t(at / perWord)] |= v << (bits * uint32_t(at % perWord));
            ++at;
        }
    }
    return pool;
}

}  // namespace

// --- RayCaster --------------------------------------------------------------------------

RayCaster::~RayCaster() {
    if (mColour) glDeleteTextures(1, &mColour);
    if (mDepth) glDeleteTextures(1, &mDepth);
    if (mTexels) glDeleteBuffers(1, &mTexels);
}

Status RayCaster::ensureTargets(uint32_t width, uint32_t height) {
    if (mColour && width == mWidth && height == mHeight) return Status::ok();
    GLint maxSide = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSide);
    if (width > uint32_t(maxSide) || height > uint32_t(maxSide))
        return {ErrorCode::kLimitExceeded, "image " + std::to_string(width) + "x" + std::to_string(height) +
                                               " exceeds GL_MAX_TEXTURE_SIZE (" + std::to_string(maxSide) + ")"};
    if (mColour) glDeleteTextures(1, &mColour);
    if (mDepth) glDeleteTextures(1, &mDepth);
    glCreateTextures(GL_TEXTURE_2D, 1, &mColour);
    glTextureStorage2D(mColour, 1, GL_RGBA32F, GLsizei(width), GLsizei(height));
    glCreateTextures(GL_TEXTURE_2D, 1, &mDepth);
    glTextureStorage2D(mDepth, 1, GL_R32F, GLsizei(width), GLsizei(height));
    for (GLuint t : {mColour, mDepth}) {
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    mWidth = width;
    mHeight = height;
    return glStatus("allocating the " + std::to_string(width) + "x" + std::to_string(height) + " frame textures");
}

Status RayCaster::dispatch(const RenderSettings& s) {
    QS_RETURN_IF_ERROR(checkRenderSettings(s, mDims));
    QS_RETURN_IF_ERROR(ensureTargets(s.width, s.height));
    const std::vector<float> tex = texels(s.tf);
    const uint64_t bytes = tex.size() * sizeof(float);
    if (!mTexels || bytes > mTexelBytes) {
        if (mTexels) glDeleteBuffers(1, &mTexels);
        glCreateBuffers(1, &mTexels);
        glNamedBufferData(mTexels, GLsizeiptr(bytes), tex.data(), GL_DYNAMIC_DRAW);
        mTexelBytes = bytes;
    } else {
        glNamedBufferSubData(mTexels, 0, GLsizeiptr(bytes), tex.data());
    }
    const kr::CameraFrame cf = kr::makeCameraFrame(s.camera, s.width, s.height);
    const Box clip = kr::clipBoxOf(s, mDims);
    const GLuint p = mProgram;
    auto loc = [p](const char* n) { return glGetUniformLocation(p, n); };
    glProgramUniform2ui(p, loc("uSize"), s.width, s.height);
    glProgramUniform3fv(p, loc("uEye"), 1, cf.eye);
    glProgramUniform3fv(p, loc("uF"), 1, cf.f);
    glProgramUniform3fv(p, loc("uR"), 1, cf.r);
    glProgramUniform3fv(p, loc("uU"), 1, cf.u);
    glProgramUniform4f(p, loc("uScale"), cf.tanX, cf.tanY, cf.sxScale, cf.syScale);
    glProgramUniform1ui(p, loc("uOrtho"), cf.ortho ? 1u : 0u);
    glProgramUniform3i(p, loc("uClipLo"), GLint(clip.x0), GLint(clip.y0), GLint(clip.z0));
    glProgramUniform3i(p, loc("uClipHi"), GLint(clip.x1), GLint(clip.y1), GLint(clip.z1));
    glProgramUniform1ui(p, loc("uMode"), s.mode == RenderMode::kSurface ? 0u : 1u);
    glProgramUniform4fv(p, loc("uBackground"), 1, s.background.data());
    glUseProgram(p);
    glBindImageTexture(0, mColour, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    glBindImageTexture(1, mDepth, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, mTexels);
    bindData();
    QS_RETURN_IF_ERROR(launch(s.width, s.height));
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_FRAMEBUFFER_BARRIER_BIT);
    return glStatus("dispatching the ray caster");
}

Status RayCaster::launch(uint32_t width, uint32_t height) {
    glDispatchCompute((width + 7) / 8, (height + 7) / 8, 1);
    return Status::ok();
}

Status RayCaster::readback(Image& out) {
    if (!mColour) return {ErrorCode::kInvalidArgument, "readback before the first dispatch"};
    out.width = mWidth;
    out.height = mHeight;
    out.rgba.resize(size_t(mWidth) * mHeight * 4);
    out.depth.resize(size_t(mWidth) * mHeight);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(mColour, 0, GL_RGBA, GL_FLOAT, GLsizei(out.rgba.size() * sizeof(float)), out.rgba.data());
    glGetTextureImage(mDepth, 0, GL_RED, GL_FLOAT, GLsizei(out.depth.size() * sizeof(float)), out.depth.data());
    return glStatus("reading the frame back");
}

Expected<Image> RayCaster::render(const RenderSettings& s) {
    QS_RETURN_IF_ERROR(dispatch(s));
    Image img;
    QS_RETURN_IF_ERROR(readback(img));
    return img;
}

void RayCaster::finish() const { glFinish(); }

// --- QuadStackGl ----------------------------------------------------------------------

struct QuadStackGl::State {
    Program program;
    // tree, gstacks, heightfields, heightfield data, mips, brick table, brick pool
    static constexpr int kBuffers = 7;
    GLuint buffers[kBuffers] = {0, 0, 0, 0, 0, 0, 0};
    std::vector<uint32_t> palette;
    uint32_t brickIndexBytes = 1;
    // The resumable traversal: ray states and two lists of unfinished rays (a count, then
    // band pixel indices), sized for `bandPixels`.
    GLuint rays = 0, lists[2] = {0, 0};
    uint64_t bandPixels = 0;
    ~State() {
        glDeleteBuffers(kBuffers, buffers);
        glDeleteBuffers(1, &rays);
        glDeleteBuffers(2, lists);
    }
};

QuadStackGl::~QuadStackGl() = default;

Expected<std::unique_ptr<QuadStackGl>> QuadStackGl::create(const QuadStack& q, std::span<const uint8_t> mips) {
    QS_RETURN_IF_ERROR(checkCurrentVersion());
    const Dims& d = q.dims();
    if (d.w > uint32_t(INT32_MAX) || d.h > uint32_t(INT32_MAX) || d.d > uint32_t(INT32_MAX))
        return {ErrorCode::kLimitExceeded, "the GL ray caster takes dimensions below 2^31 (got " + std::to_string(d.w) +
                                               "x" + std::to_string(d.h) + "x" + std::to_string(d.d) + ")"};
    if (mips.empty()) return {ErrorCode::kInvalidArgument, "the GL ray caster needs the MIPS section (none given)"};
    std::unique_ptr<QuadStackGl> r(new QuadStackGl());
    r->mDims = d;
    r->mState = std::make_unique<State>();
    State& st = *r->mState;
    QS_ASSIGN_OR_RETURN(st.program, compileEmbedded({"common.glsl", "heightfield.glsl", "quadstack.comp"}));
    r->mProgram = st.program.id();
    const QuadStackSections& s = q.sections();
    // Heightfields decoded into raw16 / raw32 fields where they fit (one load a height in
    // the shader, as the CPU's decoded copies); else Rice fields transcoded to block ones.
    GLint64 storageLimit = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &storageLimit);
    QS_ASSIGN_OR_RETURN(const std::optional<detail::DecodedHeightfields> decoded,
                        detail::decodeHeightfields(q, std::min<uint64_t>(kDecodedHeightfieldBytes, uint64_t(storageLimit)), 0));
    std::optional<UploadHeightfields> transcoded;
    if (!decoded) {
        QS_ASSIGN_OR_RETURN(transcoded, transcodeRice(q));
    }
    std::span<const layout::HeightfieldRecord> directory = s.heightfields;
    std::span<const uint8_t> data = s.heightfieldData;
    if (decoded) directory = decoded->directory, data = decoded->data;
    if (transcoded) directory = transcoded->directory, data = transcoded->data;
    QS_ASSIGN_OR_RETURN(const BrickPool pool, makeBrickPool(q));
    struct Section {
        const char* name;
        const void* data;
        uint64_t bytes;
    };
    const Section sections[State::kBuffers] = {
        {"tree section", s.nodes.data(), s.nodes.size_bytes()},
        {"gstack table", s.intervals.data(), s.intervals.size_bytes()},
        {"heightfield directory", directory.data(), directory.size_bytes()},
        {"heightfield data section", data.data(), data.size_bytes()},
        {"MIPS section", mips.data(), mips.size_bytes()},
        {"brick table", pool.table.data(), pool.table.size() * sizeof(uint32_t)},
        {"brick pool", pool.words.data(), pool.words.size() * sizeof(uint32_t)},
    };
    for (int i = 0; i < State::kBuffers; ++i) {
        QS_ASSIGN_OR_RETURN(st.buffers[i], storageBuffer(sections[i].name, sections[i].data, sections[i].bytes));
        r->mDeviceBytes += sections[i].bytes;
    }
    r->mBrickPoolBytes = pool.words.size() * sizeof(uint32_t);
    st.brickIndexBytes = pool.indexBytes;
    st.palette.assign(s.palette.begin(), s.palette.end());
    return r;
}

std::vector<float> QuadStackGl::texels(const TransferFunction& tf) const {
    std::vector<kr::TfTexel> t;
    t.reserve(mState->palette.size());
    for (uint32_t v : mState->palette) t.push_back(kr::makeTexel(tf.lookup(v)));
    return flatten(t);
}

void QuadStackGl::bindData() const {
    // Bindings 1-5: the sections; 9, 10: the brick table and pool (6-8 are the ray states
    // and the lists of unfinished rays, bound by launch()).
    for (GLuint i = 0; i < State::kBuffers; ++i)
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i < 5 ? i + 1 : i + 4, mState->buffers[i]);
    glProgramUniform3ui(mProgram, glGetUniformLocation(mProgram, "uDims"), mDims.w, mDims.h, mDims.d);
    glProgramUniform1ui(mProgram, glGetUniformLocation(mProgram, "uPaletteCount"), uint32_t(mState->palette.size()));
    glProgramUniform1ui(mProgram, glGetUniformLocation(mProgram, "uBrickIndexBytes"), mState->brickIndexBytes);
}

Status QuadStackGl::launch(uint32_t width, uint32_t height) {
    constexpr uint64_t kRayStateBytes = 48;  // quadstack.comp's RayState in std430
    State& st = *mState;
    const uint32_t bandRows = std::min<uint32_t>(height, std::max<uint32_t>(1, kBandPixels / width));
    const uint64_t bandPixels = uint64_t(width) * bandRows;
    if (bandPixels > st.bandPixels) {
        glDeleteBuffers(1, &st.rays);
        glDeleteBuffers(2, st.lists);
        glCreateBuffers(1, &st.rays);
        glNamedBufferStorage(st.rays, GLsizeiptr(bandPixels * kRayStateBytes), nullptr, 0);
        glCreateBuffers(2, st.lists);
        for (GLuint l : st.lists) glNamedBufferStorage(l, GLsizeiptr(4 * (bandPixels + 1)), nullptr, GL_DYNAMIC_STORAGE_BIT);
        st.bandPixels = bandPixels;
        QS_RETURN_IF_ERROR(glStatus("allocating the ray state of " + std::to_string(bandPixels) + " rays (" +
                                    bytesText(bandPixels * (kRayStateBytes + 8)) + ")"));
    }
    const GLuint p = mProgram;
    auto loc = [p](const char* n) { return glGetUniformLocation(p, n); };
    glProgramUniform1ui(p, loc("uBudget"), mSteps);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, st.rays);
    GLint maxGroups = 0;
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &maxGroups);
    const uint32_t zero = 0;
    mDispatches = 0;
    for (uint32_t y0 = 0; y0 < height; y0 += bandRows) {
        const uint32_t rows = std::min(bandRows, height - y0);
        glProgramUniform1ui(p, loc("uBandY0"), y0);
        glProgramUniform1ui(p, loc("uBandRows"), rows);
        uint32_t left = 0;  // rays of the band still to finish after the last dispatch
        for (uint32_t pass = 0;; ++pass) {
            const GLuint in = st.lists[pass % 2], out = st.lists[(pass + 1) % 2];
            glNamedBufferSubData(out, 0, 4, &zero);
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, in);
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, out);
            glProgramUniform1ui(p, loc("uPass"), pass == 0 ? 0u : 1u);
            glProgramUniform1ui(p, loc("uResumeCount"), left);
            if (pass == 0) {
                glDispatchCompute((width + 7) / 8, (rows + 7) / 8, 1);
            } else {  // 64 rays a group, in rows of at most maxGroups groups
                const uint32_t groups = (left + 63) / 64, across = std::min<uint32_t>(groups, uint32_t(maxGroups));
                glDispatchCompute(across, (groups + across - 1) / across, 1);
            }
            ++mDispatches;
            glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
            glGetNamedBufferSubData(out, 0, 4, &left);
            QS_RETURN_IF_ERROR(glStatus("dispatching the ray caster"));
            if (left == 0) break;
            // Every dispatch moves each unfinished ray to a strictly later t; this bounds a
            // frame only by the number of crossings along its rays, so no cap applies here.
        }
    }
    return Status::ok();
}

// --- DenseGl ----------------------------------------------------------------------------

struct DenseGl::State {
    Program program;
    GLuint texture = 0;
    std::vector<uint32_t> values;  // texture index -> attribute value
    ~State() {
        if (texture) glDeleteTextures(1, &texture);
    }
};

DenseGl::~DenseGl() = default;

Expected<std::unique_ptr<DenseGl>> DenseGl::create(const VolumeView& v) {
    QS_RETURN_IF_ERROR(checkCurrentVersion());
    const Dims& d = v.dims();
    GLint maxSide = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSide);
    if (d.w > uint32_t(maxSide) || d.h > uint32_t(maxSide) || d.d > uint32_t(maxSide))
        return {ErrorCode::kLimitExceeded, "the volume " + std::to_string(d.w) + "x" + std::to_string(d.h) + "x" +
                                               std::to_string(d.d) + " exceeds GL_MAX_3D_TEXTURE_SIZE (" +
                                               std::to_string(maxSide) + ") of " + currentRendererString()};
    std::unique_ptr<DenseGl> r(new DenseGl());
    r->mDims = d;
    r->mState = std::make_unique<State>();
    State& st = *r->mState;
    QS_ASSIGN_OR_RETURN(st.program, compileEmbedded({"common.glsl", "dense.comp"}));
    r->mProgram = st.program.id();

    // Distinct values, in increasing order, and the index of each.
    const uint64_t n = d.voxels();
    std::unordered_map<uint32_t, uint32_t> index;
    for (uint64_t i = 0; i < n; ++i) index.emplace(v.at(i), 0u);
    for (const auto& kv : index) st.values.push_back(kv.first);
    std::sort(st.values.begin(), st.values.end());
    for (uint32_t i = 0; i < st.values.size(); ++i) index[st.values[i]] = i;
    const size_t count = st.values.size();
    const GLenum internal = count <= 256 ? GL_R8UI : count <= 65536 ? GL_R16UI : GL_R32UI;
    const GLenum type = count <= 256 ? GL_UNSIGNED_BYTE : count <= 65536 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
    const size_t texelBytes = count <= 256 ? 1 : count <= 65536 ? 2 : 4;
    glCreateTextures(GL_TEXTURE_3D, 1, &st.texture);
    glTextureStorage3D(st.texture, 1, internal, GLsizei(d.w), GLsizei(d.h), GLsizei(d.d));
    glTextureParameteri(st.texture, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(st.texture, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    QS_RETURN_IF_ERROR(glStatus("allocating the dense 3D texture"));
    // Slab by slab: the staging copy stays small.
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const uint64_t slab = uint64_t(d.w) * d.h;
    std::vector<uint8_t> staging(slab * texelBytes);
    for (uint32_t z = 0; z < d.d; ++z) {
        for (uint64_t i = 0; i < slab; ++i) {
            const uint32_t idx = index.find(v.at(uint64_t(z) * slab + i))->second;
            if (texelBytes == 1)
                staging[i] = uint8_t(idx);
            else if (texelBytes == 2)
                std::memcpy(&staging[2 * i], &idx, 2);  // little-endian host
            else
                std::memcpy(&staging[4 * i], &idx, 4);
        }
        glTextureSubImage3D(st.texture, 0, 0, 0, GLint(z), GLsizei(d.w), GLsizei(d.h), 1, GL_RED_INTEGER, type,
                            staging.data());
    }
    QS_RETURN_IF_ERROR(glStatus("uploading the dense 3D texture"));
    r->mDeviceBytes = n * texelBytes;
    return r;
}

std::vector<float> DenseGl::texels(const TransferFunction& tf) const {
    std::vector<kr::TfTexel> t;
    t.reserve(mState->values.size());
    for (uint32_t v : mState->values) t.push_back(kr::makeTexel(tf.lookup(v)));
    return flatten(t);
}

void DenseGl::bindData() const { glBindTextureUnit(0, mState->texture); }

}  // namespace qs::gl
