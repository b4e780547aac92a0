// Baseline "netcdf4": the voxel grid as one NetCDF-4 (HDF5) variable, chunked and
// deflated through netcdf-c, the way national voxel models are shipped (GeoTOP: NetCDF-4
// with deflate). What a GIS user keeps today, measured with the real library.
//
// Payload (after the baseline header, Kind "NC4_"): a complete NetCDF-4 file, written by
// netcdf-c to a temporary file (the bytes a user keeps) and read in memory (nc_open_mem): dimensions
// z, y, x (the grid's d, h, w), one variable "values" of NC_UBYTE / NC_USHORT / NC_UINT
// (the attribute type), chunked (RepresentationOptions::netcdf: whole columns × 64 × 64
// by default, or cubes), deflate at the given level with the shuffle filter for 2- and
// 4-byte values, `_FillValue` = nodata when the volume has one (else no fill). The
// header's checksum covers the NetCDF file, so a changed or cut file is rejected before
// netcdf-c or HDF5 read a byte of it; a file with a valid checksum must in addition hold
// the variable with the header's dims and type.
//
// Queries: a point query is nc_get_var1 (netcdf-c decompresses the chunk that holds the
// voxel, unless its chunk cache holds it already); a box decode is nc_get_vara. The chunk
// cache is netcdf-c's per-variable cache (RepresentationOptions::netcdf.chunkCacheBytes:
// netcdf-c's default, nc_get_chunk_cache; 0 turns it off, so every query decodes a chunk). netcdf-c is not thread-safe: every
// call goes through one process-wide mutex, so queries from several threads serialise.
// Memory = the file held in memory; netcdf-c's chunk cache (chunkCacheBytes, by default
// the library's) comes on top while it answers queries.
#include <netcdf.h>
#include <netcdf_mem.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>

#include "baseline_file.h"
#include "baselines.h"

namespace qs::convert::detail {

namespace {

constexpr uint32_t kKindNetcdf4 = sectionId("NC4_");
constexpr const char* kVar = "values";

std::mutex& netcdfMutex() {
    static std::mutex m;
    return m;
}

// A fresh path in the temporary folder for one build.
std::string temporaryNcPath() {
    static std::atomic<uint64_t> counter{0};
    return (std::filesystem::temp_directory_path() /
            ("qs-netcdf4-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".nc"))
        .string();
}

Status ncStatus(int rc, const std::string& what) {
    return {ErrorCode::kIoError, "netcdf-c: " + what + ": " + nc_strerror(rc)};
}

nc_type ncType(AttrType t) {
    return t == AttrType::kU8 ? NC_UBYTE : t == AttrType::kU16 ? NC_USHORT : NC_UINT;
}

// An open in-memory dataset; closes itself.
struct NcHandle {
    int id = -1;
    NcHandle() = default;
    NcHandle(const NcHandle&) = delete;
    NcHandle& operator=(const NcHandle&) = delete;
    ~NcHandle() {
        if (id >= 0) nc_close(id);
    }
};

class Netcdf4Representation final : public PayloadRepresentation {
public:
    explicit Netcdf4Representation(const RepresentationOptions& o) : PayloadRepresentation("netcdf4", kKindNetcdf4, o) {}

    uint64_t memoryBytes() const override { return mPayload.size(); }
    bool supportsRandomAccess() const override { return true; }

    uint32_t sampleUnchecked(uint32_t x, uint32_t y, uint32_t z) const override {
        const size_t index[3] = {z, y, x};
        unsigned int v = 0;
        std::lock_guard lock(netcdfMutex());
        nc_get_var1_uint(mNc->id, mVar, index, &v);
        return v;
    }

protected:
    Status doBuild(const VolumeView& v) override {
        const NetcdfBaselineOptions& o = options().netcdf;
        if (o.chunkXY == 0) return {ErrorCode::kInvalidArgument, "netcdf4: the chunk size must be at least 1"};
        if (o.deflateLevel < 0 || o.deflateLevel > 9)
            return {ErrorCode::kInvalidArgument, "netcdf4: the deflate level must be 0..9"};
        const Dims& d = v.dims();
        std::vector<uint8_t> file;
        {
            std::lock_guard lock(netcdfMutex());
            // Written to a temporary file, not to memory: HDF5's in-memory images are padded to
            // its allocation increment, a file on disk is what a user keeps.
            const std::string path = temporaryNcPath();
            struct Remove {
                const std::string& p;
                ~Remove() { std::error_code ec; std::filesystem::remove(p, ec); }
            } remove{path};
            int nc = -1;
            if (int rc = nc_create(path.c_str(), NC_NETCDF4 | NC_CLOBBER, &nc); rc != NC_NOERR)
                return ncStatus(rc, "creating '" + path + "'");
            int dims[3], var = -1, rc = NC_NOERR;
            const size_t len[3] = {d.d, d.h, d.w};
            const char* names[3] = {"z", "y", "x"};
            for (int i = 0; i < 3 && rc == NC_NOERR; ++i) rc = nc_def_dim(nc, names[i], len[i], &dims[i]);
            if (rc == NC_NOERR) rc = nc_def_var(nc, kVar, ncType(v.type()), 3, dims, &var);
            const size_t chunks[3] = {o.chunkZ ? std::min<size_t>(o.chunkZ, d.d) : d.d, std::min<size_t>(o.chunkXY, d.h),
                                      std::min<size_t>(o.chunkXY, d.w)};
            if (rc == NC_NOERR) rc = nc_def_var_chunking(nc, var, NC_CHUNKED, chunks);
            if (rc == NC_NOERR && o.deflateLevel > 0)
                rc = nc_def_var_deflate(nc, var, attrBytes(v.type()) > 1 ? 1 : 0, 1, o.deflateLevel);
            if (rc == NC_NOERR) {
                if (v.desc().nodata) {
                    const unsigned int fill = *v.desc().nodata;
                    const uint8_t f8 = uint8_t(fill);
                    const uint16_t f16 = uint16_t(fill);
                    const void* p = v.type() == AttrType::kU8 ? static_cast<const void*>(&f8)
                                    : v.type() == AttrType::kU16 ? static_cast<const void*>(&f16)
                                                                 : static_cast<const void*>(&fill);
                    rc = nc_def_var_fill(nc, var, NC_FILL, p);
                } else {
                    rc = nc_def_var_fill(nc, var, NC_NOFILL, nullptr);
                }
            }
            if (rc == NC_NOERR) rc = nc_enddef(nc);
            if (rc == NC_NOERR) {
                const size_t start[3] = {0, 0, 0};
                rc = nc_put_vara(nc, var, start, len, v.data());
            }
            if (rc != NC_NOERR) {
                nc_abort(nc);
                return ncStatus(rc, "writing the variable");
            }
            if (int crc = nc_close(nc); crc != NC_NOERR) return ncStatus(crc, "closing '" + path + "'");
            std::ifstream in(path, std::ios::binary);
            file.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
            if (!in.good() && !in.eof()) return {ErrorCode::kIoError, "cannot read back '" + path + "'"};
        }
        return adoptFile(std::move(file), v.desc());
    }

    Status adoptPayload(std::span<const uint8_t> payload, const VolumeDesc& desc) override {
        return adoptFile(std::vector<uint8_t>(payload.begin(), payload.end()), desc);
    }

    Status doDecodeBox(const Box& box, void* out) const override {
        const size_t start[3] = {box.z0, box.y0, box.x0};
        const size_t count[3] = {box.z1 - box.z0, box.y1 - box.y0, box.x1 - box.x0};
        std::lock_guard lock(netcdfMutex());
        if (int rc = nc_get_vara(mNc->id, mVar, start, count, out); rc != NC_NOERR)
            return ncStatus(rc, "reading a box");
        return Status::ok();
    }

private:
    // Opens `file` in memory and checks that it holds the variable with desc's dims and
    // type; on success takes it, else keeps the previous content.
    Status adoptFile(std::vector<uint8_t> file, const VolumeDesc& desc) {
        std::lock_guard lock(netcdfMutex());  // before the handle: it closes under the lock
        auto handle = std::make_unique<NcHandle>();
        if (int rc = nc_open_mem("netcdf4", NC_NOWRITE, file.size(), file.data(), &handle->id); rc != NC_NOERR) {
            handle->id = -1;
            return {ErrorCode::kCorrupt, std::string("NC4_ payload: not a NetCDF file netcdf-c can open: ") + nc_strerror(rc)};
        }
        int var = -1, ndims = 0, format = 0;
        nc_type type = NC_NAT;
        if (nc_inq_format(handle->id, &format) != NC_NOERR || format != NC_FORMAT_NETCDF4)
            return {ErrorCode::kCorrupt, "NC4_ payload: not a NetCDF-4 file"};
        if (nc_inq_varid(handle->id, kVar, &var) != NC_NOERR)
            return {ErrorCode::kCorrupt, std::string("NC4_ payload: no variable '") + kVar + "'"};
        int dimIds[NC_MAX_VAR_DIMS];
        if (nc_inq_var(handle->id, var, nullptr, &type, &ndims, dimIds, nullptr) != NC_NOERR || ndims != 3)
            return {ErrorCode::kCorrupt, std::string("NC4_ payload: '") + kVar + "' is not a 3D variable"};
        if (type != ncType(desc.type))
            return {ErrorCode::kCorrupt, std::string("NC4_ payload: '") + kVar + "' is not of the header's type"};
        const size_t want[3] = {desc.dims.d, desc.dims.h, desc.dims.w};
        for (int i = 0; i < 3; ++i) {
            size_t len = 0;
            if (nc_inq_dimlen(handle->id, dimIds[i], &len) != NC_NOERR || len != want[i])
                return {ErrorCode::kCorrupt, std::string("NC4_ payload: the dimensions of '") + kVar +
                                                 "' are not the header's " + std::to_string(desc.dims.w) + "x" +
                                                 std::to_string(desc.dims.h) + "x" + std::to_string(desc.dims.d)};
        }
        // Set explicitly: a dataset opened in memory does not get netcdf-c's default cache.
        size_t cache = 0, slots = 0;
        float preemption = 0.75f;
        if (int rc = nc_get_chunk_cache(&cache, &slots, &preemption); rc != NC_NOERR)
            return ncStatus(rc, "reading the default chunk cache");
        if (const int64_t c = options().netcdf.chunkCacheBytes; c >= 0) cache = size_t(c), slots = c ? slots : 0;
        if (int rc = nc_set_var_chunk_cache(handle->id, var, cache, slots, preemption); rc != NC_NOERR)
            return ncStatus(rc, "setting the chunk cache");
        mNc.reset();                 // the previous dataset reads the previous payload: close it first
        mPayload = std::move(file);  // nc_open_mem reads this buffer in place: it is never touched again
        mNc = std::move(handle);
        mVar = var;
        return Status::ok();
    }

    std::unique_ptr<NcHandle> mNc;
    int mVar = -1;
};

}  // namespace

std::unique_ptr<Representation> makeNetcdf4Representation(const RepresentationOptions& options) {
    return std::make_unique<Netcdf4Representation>(options);
}

}  // namespace qs::convert::detail
