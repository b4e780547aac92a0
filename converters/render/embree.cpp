// The B-rep baseline (qs/convert/embree.h): the shown units' voxel-face boundary as a
// triangle mesh traced by Embree 3. The only translation unit that includes Embree.
#include "qs/convert/embree.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <string>
#include <unordered_map>

#include "qs/detail/render_kernel.h"

namespace qs::convert {

namespace {

using namespace qs::detail::render;

// Shown flags of a volume's values (a table for u8 / u16, a map for u32) and the list of
// the values present with their flags.
class ShownOf {
public:
    ShownOf(const VolumeView& v, const TransferFunction& tf) : mType(v.type()) {
        const uint64_t n = v.dims().voxels();
        if (mType != AttrType::kU32) {
            std::vector<uint8_t> seen(size_t(1) << (8 * attrBytes(mType)), 0);
            for (uint64_t i = 0; i < n; ++i) seen[v.at(i)] = 1;
            mTable.assign(seen.size(), 0);
            for (size_t i = 0; i < seen.size(); ++i) {
                mTable[i] = tf.lookup(uint32_t(i)).shown();
                if (seen[i]) mPresent.emplace_back(uint32_t(i), mTable[i] != 0);
            }
        } else {
            uint32_t last = 0;
            for (uint64_t i = 0; i < n; ++i) {
                const uint32_t x = v.at(i);
                if (i && x == last) continue;
                last = x;
                if (!mMap.count(x)) mMap.emplace(x, tf.lookup(x).shown());
            }
            mPresent.assign(mMap.begin(), mMap.end());
            std::sort(mPresent.begin(), mPresent.end());
        }
    }
    bool operator()(uint32_t value) const {
        if (mType != AttrType::kU32) return mTable[value];
        const auto it = mMap.find(value);
        return it != mMap.end() && it->second;
    }
    const std::vector<std::pair<uint32_t, bool>>& present() const { return mPresent; }

private:
    AttrType mType;
    std::vector<uint8_t> mTable;
    std::unordered_map<uint32_t, bool> mMap;
    std::vector<std::pair<uint32_t, bool>> mPresent;
};

}  // namespace

struct EmbreeScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<float> vertices;     // x, y, z per vertex, then one float of padding (Embree reads 16 bytes)
    std::vector<uint32_t> indices;   // three per triangle
    std::vector<uint32_t> faceAttr;  // per triangle: index into values << 2 | face axis
    std::vector<uint32_t> values;    // the shown values that have faces
    std::vector<std::pair<uint32_t, bool>> present;  // every value of the volume, and whether it was shown
    Box clip;
    Dims dims;
    std::atomic<int64_t> embreeBytes{0};

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

EmbreeScene::~EmbreeScene() = default;

uint64_t EmbreeScene::memoryBytes() const {
    const Impl& m = *mImpl;
    return m.vertices.capacity() * sizeof(float) + m.indices.capacity() * sizeof(uint32_t) +
           m.faceAttr.capacity() * sizeof(uint32_t) + uint64_t(std::max<int64_t>(0, m.embreeBytes.load()));
}

Expected<std::unique_ptr<EmbreeScene>> EmbreeScene::build(const VolumeView& v, const TransferFunction& tf,
                                                          const std::optional<Box>& clipOpt, unsigned threads) {
    const auto t0 = std::chrono::steady_clock::now();
    const Dims& d = v.dims();
    const Box clip = clipOpt ? *clipOpt : Box{0, 0, 0, d.w, d.h, d.d};
    if (clip.x0 >= clip.x1 || clip.y0 >= clip.y1 || clip.z0 >= clip.z1 || clip.x1 > d.w || clip.y1 > d.h ||
        clip.z1 > d.d)
        return Status(ErrorCode::kInvalidArgument, "Embree mesh: the clip box is empty or not inside the volume");
    std::unique_ptr<EmbreeScene> es(new EmbreeScene());
    es->mImpl = std::make_unique<Impl>();
    Impl& m = *es->mImpl;
    m.clip = clip;
    m.dims = d;

    // --- The mesh, one voxel layer at a time with two planes of lattice vertex ids ------
    const ShownOf shown(v, tf);
    const uint32_t bw = clip.x1 - clip.x0, bh = clip.y1 - clip.y0;
    const size_t planeSize = size_t(bw + 1) * (bh + 1);
    std::vector<uint32_t> lower(planeSize, UINT32_MAX), upper(planeSize, UINT32_MAX);
    std::unordered_map<uint32_t, uint32_t> valueIndex;
    bool overflow = false;
    auto vertex = [&](uint32_t x, uint32_t y, uint32_t z, uint32_t layer) {
        std::vector<uint32_t>& plane = z == layer ? lower : upper;
        uint32_t& id = plane[size_t(y - clip.y0) * (bw + 1) + (x - clip.x0)];
        if (id == UINT32_MAX) {
            if (m.vertices.size() / 3 >= UINT32_MAX - 1) overflow = true;
            id = uint32_t(m.vertices.size() / 3);
            m.vertices.insert(m.vertices.end(), {float(x), float(y), float(z)});
        }
        return id;
    };
    auto shownAt = [&](int64_t x, int64_t y, int64_t z) {
        if (x < clip.x0 || x >= clip.x1 || y < clip.y0 || y >= clip.y1 || z < clip.z0 || z >= clip.z1) return false;
        return shown(v.at(uint32_t(x), uint32_t(y), uint32_t(z)));
    };
    try {
        for (uint32_t z = clip.z0; z < clip.z1; ++z) {
            for (uint32_t y = clip.y0; y < clip.y1; ++y)
                for (uint32_t x = clip.x0; x < clip.x1; ++x) {
                    const uint32_t value = v.at(x, y, z);
                    if (!shown(value)) continue;
                    // Corners of the voxel: bit 0 x+1, bit 1 y+1, bit 2 z+1.
                    auto corner = [&](uint32_t c) { return vertex(x + (c & 1), y + ((c >> 1) & 1), z + (c >> 2), z); };
                    // Faces: axis, neighbour offset, the four corners in order around the face.
                    static constexpr struct {
                        int axis, dx, dy, dz;
                        uint32_t c[4];
                    } kFaces[6] = {{0, -1, 0, 0, {0, 2, 6, 4}}, {0, 1, 0, 0, {1, 5, 7, 3}}, {1, 0, -1, 0, {0, 4, 5, 1}},
                                   {1, 0, 1, 0, {2, 3, 7, 6}},  {2, 0, 0, -1, {0, 1, 3, 2}}, {2, 0, 0, 1, {4, 6, 7, 5}}};
                    for (const auto& f : kFaces) {
                        if (shownAt(int64_t(x) + f.dx, int64_t(y) + f.dy, int64_t(z) + f.dz)) continue;
                        auto it = valueIndex.find(value);
                        if (it == valueIndex.end()) {
                            it = valueIndex.emplace(value, uint32_t(m.values.size())).first;
                            m.values.push_back(value);
                        }
                        const uint32_t q[4] = {corner(f.c[0]), corner(f.c[1]), corner(f.c[2]), corner(f.c[3])};
                        m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
                        const uint32_t attr = it->second << 2 | uint32_t(f.axis);
                        m.faceAttr.insert(m.faceAttr.end(), {attr, attr});
                    }
                }
            lower.swap(upper);
            std::fill(upper.begin(), upper.end(), UINT32_MAX);
            if (m.indices.size() / 3 >= UINT32_MAX) overflow = true;
            if (overflow)
                return Status(ErrorCode::kLimitExceeded, "Embree mesh: more than 2^32 vertices or triangles");
        }
        m.vertices.push_back(0.0f);
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "Embree mesh: out of memory");
    }
    m.present = shown.present();
    es->mTriangles = m.indices.size() / 3;
    es->mVertices = (m.vertices.size() - 1) / 3;

    // --- Embree ------------------------------------------------------------------------
    const std::string config = threads ? "threads=" + std::to_string(threads) : std::string();
    m.device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (!m.device) return Status(ErrorCode::kUnsupported, "Embree: cannot create a device");
    rtcSetDeviceMemoryMonitorFunction(
        m.device,
        [](void* user, ssize_t bytes, bool) {
            static_cast<Impl*>(user)->embreeBytes += bytes;
            return true;
        },
        &m);
    m.scene = rtcNewScene(m.device);
    rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
    if (es->mTriangles) {
        RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.vertices.data(), 0,
                                   3 * sizeof(float), size_t(es->mVertices));
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0,
                                   3 * sizeof(uint32_t), size_t(es->mTriangles));
        rtcCommitGeometry(g);
        rtcAttachGeometry(m.scene, g);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(m.scene);
    if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE)
        return Status(ErrorCode::kUnsupported, "Embree cannot build the scene (error " +
                                                   std::to_string(int(rtcGetDeviceError(m.device))) + ")");
    es->mBuildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return es;
}

Status EmbreeScene::matches(const RenderSettings& s) const {
    const Impl& m = *mImpl;
    const Box clip = clipBoxOf(s, m.dims);
    if (clip.x0 != m.clip.x0 || clip.y0 != m.clip.y0 || clip.z0 != m.clip.z0 || clip.x1 != m.clip.x1 ||
        clip.y1 != m.clip.y1 || clip.z1 != m.clip.z1)
        return {ErrorCode::kInvalidArgument, "the Embree mesh was built for another clip box"};
    for (const auto& [value, wasShown] : m.present)
        if (s.tf.lookup(value).shown() != wasShown)
            return {ErrorCode::kInvalidArgument,
                    "the Embree mesh was built with value " + std::to_string(value) + (wasShown ? " shown" : " not shown")};
    return Status::ok();
}

Expected<Image> EmbreeScene::render(const RenderSettings& s) const {
    const Impl& m = *mImpl;
    QS_RETURN_IF_ERROR(checkRenderSettings(s, m.dims));
    if (s.mode != RenderMode::kSurface)
        return Status(ErrorCode::kUnsupported, "the Embree B-rep baseline renders surface mode only");
    QS_RETURN_IF_ERROR(matches(s));
    std::vector<TfTexel> texels(m.values.size());
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = makeTexel(s.tf.lookup(m.values[i]));
    Image out;
    renderFrame(s, m.dims, out, [&](const Ray& r, const RayRange&, const Box&, auto& sink) {
        RTCRayHit rh;
        rh.ray.org_x = r.o[0], rh.ray.org_y = r.o[1], rh.ray.org_z = r.o[2];
        rh.ray.dir_x = r.d[0], rh.ray.dir_y = r.d[1], rh.ray.dir_z = r.d[2];
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = kInf;
        rh.ray.time = 0.0f;
        rh.ray.mask = UINT32_MAX;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(m.scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
        const uint32_t attr = m.faceAttr[rh.hit.primID];
        const uint32_t key = attr >> 2;
        sink.add(key, texels[key], rh.ray.tfar, rh.ray.tfar, [&] { return int(attr & 3u); });
    });
    return out;
}

}  // namespace qs::convert
