// The Representation interface: the checks and timing every implementation shares,
// the factory by name, and opening a representation file by its magic bytes.
#include "qs/convert/representation.h"

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>

#include "baseline_file.h"
#include "baselines.h"
#include "qs/io.h"

namespace qs::convert {

namespace {

std::string boxText(const Box& b) {
    return "[" + std::to_string(b.x0) + "," + std::to_string(b.x1) + ")x[" + std::to_string(b.y0) + "," +
           std::to_string(b.y1) + ")x[" + std::to_string(b.z0) + "," + std::to_string(b.z1) + ")";
}

Expected<std::vector<uint8_t>> readBytes(const std::string& path, uint64_t limit = UINT64_MAX) {
    QS_RETURN_IF_ERROR(checkRegularFile(path));
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) return Status(ErrorCode::kIoError, "cannot open '" + path + "': " + std::strerror(errno));
    const std::streamoff size = f.tellg();
    if (size < 0) return Status(ErrorCode::kIoError, "cannot get the size of '" + path + "'");
    const uint64_t n = std::min<uint64_t>(uint64_t(size), limit);
    std::vector<uint8_t> bytes;
    try {
        bytes.resize(size_t(n));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(n) + " bytes to read '" + path + "'");
    }
    f.seekg(0);
    if (!f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(n)))
        return Status(ErrorCode::kIoError, "cannot read '" + path + "'");
    return bytes;
}

}  // namespace

Status Representation::build(const VolumeView& volume) {
    QS_RETURN_IF_ERROR(checkDims(volume.dims(), volume.type()));
    if (volume.data() == nullptr) return {ErrorCode::kInvalidArgument, "volume without data"};
    const auto t0 = std::chrono::steady_clock::now();
    Status s = doBuild(volume);
    const auto t1 = std::chrono::steady_clock::now();
    if (!s) return s.withContext("building " + mName + ": ");
    mDesc = volume.desc();
    mHasData = true;
    mBuildSeconds = std::chrono::duration<double>(t1 - t0).count();
    return Status::ok();
}

Expected<uint64_t> Representation::fileBytes() const {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize());
    return uint64_t(bytes.size());
}

Status Representation::save(const std::string& path) const {
    if (!mHasData) return {ErrorCode::kInvalidArgument, mName + ": nothing to save (not built or loaded)"};
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize());
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

Status Representation::load(std::span<const uint8_t> bytes) {
    VolumeDesc desc;
    QS_RETURN_IF_ERROR(doLoad(bytes, desc));
    mDesc = desc;
    mHasData = true;
    mBuildSeconds = 0;
    return Status::ok();
}

Status Representation::doLoadFile(const std::string& path, VolumeDesc& desc) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, readBytes(path));
    return doLoad(bytes, desc);
}

Status Representation::loadFile(const std::string& path) {
    VolumeDesc desc;
    QS_RETURN_IF_ERROR(doLoadFile(path, desc).withContext("reading '" + path + "': "));
    mDesc = desc;
    mHasData = true;
    mBuildSeconds = 0;
    return Status::ok();
}

Expected<uint32_t> Representation::sample(uint32_t x, uint32_t y, uint32_t z) const {
    if (!mHasData) return Status(ErrorCode::kInvalidArgument, mName + ": no data (not built or loaded)");
    if (!supportsRandomAccess())
        return Status(ErrorCode::kUnsupported, mName + " offers no random access (decode a box instead)");
    const Dims& d = mDesc.dims;
    if (x >= d.w || y >= d.h || z >= d.d)
        return Status(ErrorCode::kOutOfRange, "voxel (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                                                  std::to_string(z) + ") is outside the volume " + std::to_string(d.w) +
                                                  "x" + std::to_string(d.h) + "x" + std::to_string(d.d));
    return sampleUnchecked(x, y, z);
}

Status Representation::decodeBoxInto(const Box& box, void* out, size_t outBytes) const {
    if (!mHasData) return {ErrorCode::kInvalidArgument, mName + ": no data (not built or loaded)"};
    const Dims& d = mDesc.dims;
    if (box.x0 >= box.x1 || box.y0 >= box.y1 || box.z0 >= box.z1 || box.x1 > d.w || box.y1 > d.h || box.z1 > d.d)
        return {ErrorCode::kOutOfRange, "box " + boxText(box) + " is empty or not inside the volume " +
                                            std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d)};
    const uint64_t need = box.dims().voxels() * attrBytes(mDesc.type);
    if (outBytes != need)
        return {ErrorCode::kInvalidArgument, "output buffer of " + std::to_string(outBytes) + " bytes for box " +
                                                 boxText(box) + ", which needs " + std::to_string(need)};
    return doDecodeBox(box, out);
}

Expected<Volume> Representation::decodeBox(const Box& box) const {
    if (!mHasData) return Status(ErrorCode::kInvalidArgument, mName + ": no data (not built or loaded)");
    VolumeDesc desc = mDesc;
    desc.dims = box.dims();
    if (box.x0 >= box.x1 || box.y0 >= box.y1 || box.z0 >= box.z1) desc.dims = {1, 1, 1};
    QS_ASSIGN_OR_RETURN(Volume v, Volume::create(desc));
    QS_RETURN_IF_ERROR(decodeBoxInto(box, v.data(), v.byteSize()));
    return v;
}

Expected<Volume> Representation::decode() const {
    const Dims& d = mDesc.dims;
    return decodeBox(Box{0, 0, 0, d.w, d.h, d.d});
}

Expected<Representation::RenderResult> Representation::render(const RenderSettings& settings) const {
    if (!mHasData) return Status(ErrorCode::kInvalidArgument, mName + ": no data (not built or loaded)");
    if (!supportsRendering()) return Status(ErrorCode::kUnsupported, mName + " has no ray caster");
    QS_RETURN_IF_ERROR(checkRenderSettings(settings, mDesc.dims));
    RenderResult r;
    const auto t0 = std::chrono::steady_clock::now();
    Status s = doRender(settings, r.image);
    const auto t1 = std::chrono::steady_clock::now();
    if (!s) return s.withContext("rendering " + mName + ": ");
    r.seconds = std::chrono::duration<double>(t1 - t0).count();
    return r;
}

Status Representation::doRender(const RenderSettings&, Image&) const {
    return {ErrorCode::kUnsupported, mName + " has no ray caster"};
}

namespace {

#ifdef QS_HAVE_VDB
// OpenVDB files start with the 64-bit magic 0x56444220 (" BDV" little-endian).
constexpr uint8_t kVdbMagic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
#endif

// Every representation, in the order of representationNames(): a file of it is
// recognised by its 8 magic bytes or, for the baseline files of baseline_file.h, by the
// kind in their common header. A new representation is one row here.
struct RepresentationEntry {
    std::string_view name;
    uint32_t kind;         // baseline-file kind (baseline_file.h); 0: not a baseline file
    const uint8_t* magic;  // 8 bytes at offset 0 of its files; nullptr: by kind
    std::unique_ptr<Representation> (*make)(const RepresentationOptions&);
};

constexpr RepresentationEntry kRepresentations[] = {
    {"dense", detail::kKindDense, nullptr, &detail::makeDenseRepresentation},
    {"sbr", detail::kKindSbr, nullptr, &detail::makeSbrRepresentation},
    {"octree", detail::kKindOctree, nullptr, &detail::makeOctreeRepresentation},
    {"gigavoxels", detail::kKindGigaVoxels, nullptr, &detail::makeGigaVoxelsRepresentation},
    {"block444", detail::kKindBlock444, nullptr, &detail::makeBlock444Representation},
#ifdef QS_HAVE_VDB  // QS_WITH_VDB (cmake/QuadStackFeatures.cmake)
    {"openvdb", 0, kVdbMagic, &detail::makeOpenVdbRepresentation},
#endif
#ifdef QS_HAVE_NETCDF  // QS_WITH_NETCDF
    {"netcdf4", sectionId("NC4_"), nullptr, &detail::makeNetcdf4Representation},
#endif
    {"zstd", detail::kKindZstd, nullptr, &detail::makeZstdRepresentation},
    {"xz", detail::kKindXz, nullptr, &detail::makeXzRepresentation},
    {"quadstack", 0, kMagic, &detail::makeQuadStackRepresentation},
};
constexpr size_t kRepresentationCount = std::size(kRepresentations);

}  // namespace

std::span<const std::string_view> representationNames() {
    static constexpr std::array<std::string_view, kRepresentationCount> kNames = [] {
        std::array<std::string_view, kRepresentationCount> names{};
        for (size_t i = 0; i < kRepresentationCount; ++i) names[i] = kRepresentations[i].name;
        return names;
    }();
    return kNames;
}

Expected<std::unique_ptr<Representation>> makeRepresentation(std::string_view name,
                                                             const RepresentationOptions& options) {
    for (const RepresentationEntry& e : kRepresentations)
        if (e.name == name) return e.make(options);
    std::string known;
    for (std::string_view n : representationNames()) known += (known.empty() ? "" : ", ") + std::string(n);
    return Status(ErrorCode::kNotFound, "unknown representation '" + std::string(name) + "' (known: " + known + ")");
}

Expected<std::string> identifyRepresentation(std::span<const uint8_t> head) {
    if (head.size() >= 8)
        for (const RepresentationEntry& e : kRepresentations)
            if (e.magic && std::memcmp(head.data(), e.magic, 8) == 0) return std::string(e.name);
    const uint32_t kind = detail::peekBaselineKind(head);
    if (kind == 0)
        return Status(ErrorCode::kBadMagic, "not a representation file (neither .qs, .vdb nor a baseline header)");
    for (const RepresentationEntry& e : kRepresentations)
        if (e.kind == kind) return std::string(e.name);
    return Status(ErrorCode::kBadMagic, "baseline file of unknown kind '" + sectionName(kind) + "'");
}

Expected<std::unique_ptr<Representation>> readRepresentation(const std::string& path,
                                                             const RepresentationOptions& options) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> head, readBytes(path, 16));
    auto name = identifyRepresentation(head);
    if (!name) return name.status().withContext("reading '" + path + "': ");
    QS_ASSIGN_OR_RETURN(std::unique_ptr<Representation> rep, makeRepresentation(*name, options));
    QS_RETURN_IF_ERROR(rep->loadFile(path));
    return rep;
}

namespace detail {

void copyBoxPlanes(const uint8_t* planes, uint32_t w, uint32_t h, uint32_t zFirst, size_t valueBytes,
                   const Box& box, uint32_t zLo, uint32_t zHi, uint8_t* out) {
    const size_t rowBytes = size_t(box.x1 - box.x0) * valueBytes;
    const uint64_t bw = box.x1 - box.x0, bh = box.y1 - box.y0;
    for (uint32_t z = zLo; z < zHi; ++z)
        for (uint32_t y = box.y0; y < box.y1; ++y) {
            const uint8_t* src = planes + ((uint64_t(z - zFirst) * h + y) * w + box.x0) * valueBytes;
            uint8_t* dst = out + ((uint64_t(z - box.z0) * bh + (y - box.y0)) * bw) * valueBytes;
            std::memcpy(dst, src, rowBytes);
        }
}

}  // namespace detail

}  // namespace qs::convert
