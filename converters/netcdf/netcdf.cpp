// CF-style NetCDF voxel models in and out (contract in qs/convert/netcdf.h), through the
// netCDF C API. CF conventions 1.8: coordinate variables (§4, §5), axis / positive /
// standard_name (§4.1–§4.3), _FillValue and missing_value (§2.5.1), packed data (§8.1),
// flag_values / flag_meanings (§3.5), grid mapping variables (§5.6).
#include "qs/convert/netcdf.h"

#include <netcdf.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <iterator>
#include <sstream>

#include "qs/convert/atomic_file.h"
#include "qs/crs.h"
#include "qs/io.h"
#include "qs/surface.h"

namespace qs::convert {

namespace {

using nlohmann::json;

constexpr int kX = 0, kY = 1, kZ = 2;
constexpr const char* kAxisNames[3] = {"x", "y", "z"};
constexpr uint64_t kChunkBytes = uint64_t(32) << 20;  // double buffer per read/write call

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string numberText(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
}

Status ncStatus(int rc, const std::string& what) {
    return {ErrorCode::kIoError, what + ": " + nc_strerror(rc)};
}

// A failed NetCDF write of `output`. netcdf-c reports a full disk as "NetCDF: HDF error"
// (HDF5's write(2) failed with ENOSPC), so the message names the output file and the free
// space of its file system, and says that the disk is full when errno is ENOSPC (EDQUOT:
// the quota) or may be when less than 1 MiB is left.
Status ncWriteStatus(int rc, const std::string& what, const std::string& output) {
    const int err = errno;  // the failed system call's, if the library's failure was one
    std::vector<std::string> parts;
    if (what.find("'" + output + "'") == std::string::npos) parts.push_back("writing '" + output + "'");
    struct statvfs fs;
    const std::filesystem::path p(output);
    const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
    const bool known = ::statvfs(dir.c_str(), &fs) == 0;
    const uint64_t free = known ? uint64_t(fs.f_bavail) * fs.f_frsize : 0;
    if (known) parts.push_back(std::to_string(free) + " bytes free on its file system");
    if (err == ENOSPC || err == EDQUOT) parts.push_back(std::strerror(err));
    std::string detail;
    for (const std::string& part : parts) detail += (detail.empty() ? "" : ", ") + part;
    if (err == ENOSPC)
        detail += ": the disk is full";
    else if (err == EDQUOT)
        detail += ": the disk quota is used up";
    else if (known && free < (uint64_t(1) << 20))
        detail += ": the disk may be full";
    return {ErrorCode::kIoError, what + ": " + nc_strerror(rc) + (detail.empty() ? "" : " (" + detail + ")")};
}

std::optional<std::string> textAttribute(int nc, int var, const char* name) {
    nc_type type;
    size_t len;
    if (nc_inq_att(nc, var, name, &type, &len) != NC_NOERR) return std::nullopt;
    if (type == NC_CHAR) {
        std::string s(len, '\0');
        if (len && nc_get_att_text(nc, var, name, s.data()) != NC_NOERR) return std::nullopt;
        while (!s.empty() && s.back() == '\0') s.pop_back();
        return s;
    }
    if (type == NC_STRING && len == 1) {
        char* p = nullptr;
        if (nc_get_att_string(nc, var, name, &p) != NC_NOERR) return std::nullopt;
        std::string s = p ? p : "";
        nc_free_string(1, &p);
        return s;
    }
    return std::nullopt;
}

std::optional<std::vector<double>> numberAttribute(int nc, int var, const char* name) {
    nc_type type;
    size_t len;
    if (nc_inq_att(nc, var, name, &type, &len) != NC_NOERR || type == NC_CHAR || type == NC_STRING || len == 0)
        return std::nullopt;
    std::vector<double> v(len);
    if (nc_get_att_double(nc, var, name, v.data()) != NC_NOERR) return std::nullopt;
    return v;
}

// All attributes of a variable as JSON (text as strings, numbers as arrays), except those
// the converter writes itself.
json attributesJson(int nc, int var, std::initializer_list<const char*> skip) {
    json out = json::object();
    int natts = 0;
    nc_inq_varnatts(nc, var, &natts);
    for (int a = 0; a < natts; ++a) {
        char name[NC_MAX_NAME + 1];
        if (nc_inq_attname(nc, var, a, name) != NC_NOERR) continue;
        if (std::any_of(skip.begin(), skip.end(), [&](const char* s) { return std::strcmp(s, name) == 0; })) continue;
        if (auto t = textAttribute(nc, var, name))
            out[name] = *t;
        else if (auto n = numberAttribute(nc, var, name))
            out[name] = *n;
    }
    return out;
}

Status putAttributes(int nc, int var, const json& attrs) {
    if (!attrs.is_object()) return Status::ok();
    for (const auto& [name, value] : attrs.items()) {
        int rc = NC_NOERR;
        if (value.is_string()) {
            const std::string s = value.get<std::string>();
            rc = nc_put_att_text(nc, var, name.c_str(), s.size(), s.c_str());
        } else if (value.is_number_integer()) {  // e.g. epsg_code: an int, as GDAL and CF readers expect
            const int v = value.get<int>();
            rc = nc_put_att_int(nc, var, name.c_str(), NC_INT, 1, &v);
        } else if (value.is_number()) {
            const double v = value.get<double>();
            rc = nc_put_att_double(nc, var, name.c_str(), NC_DOUBLE, 1, &v);
        } else if (value.is_array() && !value.empty() && value[0].is_number()) {
            const std::vector<double> v = value.get<std::vector<double>>();
            rc = nc_put_att_double(nc, var, name.c_str(), NC_DOUBLE, v.size(), v.data());
        }
        if (rc != NC_NOERR) return ncStatus(rc, "cannot write attribute '" + name + "'");
    }
    return Status::ok();
}

std::string typeName(nc_type t) {
    switch (t) {
        case NC_BYTE: return "byte";
        case NC_UBYTE: return "ubyte";
        case NC_SHORT: return "short";
        case NC_USHORT: return "ushort";
        case NC_INT: return "int";
        case NC_UINT: return "uint";
        case NC_INT64: return "int64";
        case NC_UINT64: return "uint64";
        case NC_FLOAT: return "float";
        case NC_DOUBLE: return "double";
        default: return "";
    }
}

std::optional<nc_type> typeFromName(const std::string& s) {
    for (nc_type t : {NC_BYTE, NC_UBYTE, NC_SHORT, NC_USHORT, NC_INT, NC_UINT, NC_INT64, NC_UINT64, NC_FLOAT, NC_DOUBLE})
        if (typeName(t) == s) return t;
    return std::nullopt;
}

// The netCDF default fill value, which CF treats as missing when _FillValue is absent;
// byte types have none (NUG: their default fill is not used to detect missing data).
std::optional<double> defaultFill(nc_type t) {
    switch (t) {
        case NC_SHORT: return double(NC_FILL_SHORT);
        case NC_USHORT: return double(NC_FILL_USHORT);
        case NC_INT: return double(NC_FILL_INT);
        case NC_UINT: return double(NC_FILL_UINT);
        case NC_INT64: return double(NC_FILL_INT64);
        case NC_UINT64: return double(NC_FILL_UINT64);
        case NC_FLOAT: return double(NC_FILL_FLOAT);
        case NC_DOUBLE: return NC_FILL_DOUBLE;
        default: return std::nullopt;
    }
}

// Axis of a dimension from its coordinate variable's attributes, else its name; -1 if unknown.
int axisOf(int nc, const std::string& dimName, int coordVar) {
    if (coordVar >= 0) {
        if (auto a = textAttribute(nc, coordVar, "axis")) {
            const std::string s = lower(*a);
            if (s == "x") return kX;
            if (s == "y") return kY;
            if (s == "z") return kZ;
        }
        if (auto sn = textAttribute(nc, coordVar, "standard_name")) {
            const std::string s = lower(*sn);
            if (s == "projection_x_coordinate" || s == "longitude" || s == "grid_longitude") return kX;
            if (s == "projection_y_coordinate" || s == "latitude" || s == "grid_latitude") return kY;
            if (s == "height" || s == "depth" || s == "altitude" || s.rfind("height_above", 0) == 0) return kZ;
        }
        if (textAttribute(nc, coordVar, "positive")) return kZ;
    }
    const std::string n = lower(dimName);
    if (n == "x" || n == "lon" || n == "longitude" || n == "easting") return kX;
    if (n == "y" || n == "lat" || n == "latitude" || n == "northing") return kY;
    if (n == "z" || n == "depth" || n == "height" || n == "elevation" || n == "altitude" || n == "level" || n == "lev")
        return kZ;
    return -1;
}

std::optional<uint32_t> parseEpsg(int nc, int var) {
    for (const char* name : {"epsg_code", "EPSG_code", "epsg"}) {
        if (auto n = numberAttribute(nc, var, name); n && n->size() == 1 && (*n)[0] > 0 && (*n)[0] == std::floor((*n)[0]))
            return uint32_t((*n)[0]);
        if (auto t = textAttribute(nc, var, name)) {
            std::string s = lower(*t);
            if (s.rfind("epsg:", 0) == 0) s = s.substr(5);
            char* end = nullptr;
            const unsigned long v = std::strtoul(s.c_str(), &end, 10);
            if (end && end != s.c_str() && *end == '\0' && v > 0 && v < 0xFFFFFFFFul) return uint32_t(v);
        }
    }
    return std::nullopt;
}

std::string linearUnitName(const std::string& units) {
    const std::string u = lower(units);
    if (u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters") return "metre";
    return units;
}

}  // namespace

// --- Import ---------------------------------------------------------------------------

struct NetcdfSource::Impl {
    std::string path;
    int nc = -1;
    int var = -1;
    std::string varName;
    nc_type varType = NC_NAT;
    std::array<std::string, 3> dimName;
    std::array<size_t, 3> dimLen{};
    std::array<int, 3> axisOfDim{};  // file dimension -> axis
    std::array<bool, 3> reversed{};  // per axis: file index runs against the voxel index
    bool depth = false;
    std::optional<double> fill, missing;
    bool sawNaN = false;  // NaN marks nodata in the data
    double scale = 1.0, offset = 0.0;
    // NetcdfImportOptions::tolerance: codes round((v - qOrigin) / qStep).
    std::optional<double> tolerance;
    double qStep = 1.0, qOrigin = 0.0;
    VolumeDesc desc;
    std::optional<Georeference> georef;
    AttributeTable attributes;
    std::string layout;
    std::vector<std::string> notes;
    std::vector<double> buffer;

    ~Impl() {
        if (nc >= 0) nc_close(nc);
    }

    std::string dimsText() const {
        return "(" + dimName[0] + ", " + dimName[1] + ", " + dimName[2] + ")";
    }
    uint32_t axisLen(int axis) const {
        for (int d = 0; d < 3; ++d)
            if (axisOfDim[d] == axis) return uint32_t(dimLen[d]);
        return 0;
    }
    bool isNodata(double raw) const {
        return std::isnan(raw) || (fill && raw == *fill) || (missing && raw == *missing);
    }

    // Reads voxel planes [z0, z0 + nz) (voxel order, z up) and calls
    // fn(x, y, z - z0, raw value, file index) for every element, in file order.
    template <typename Fn>
    Status forPlanes(uint32_t z0, uint32_t nz, Fn&& fn) {
        return forBox({0, 0, z0}, {axisLen(kX), axisLen(kY), nz}, fn);
    }

    // Reads the voxel box [lo, lo + n) (per axis x, y, z) and calls fn(x - lo_x, y - lo_y,
    // z - lo_z, raw value, file index) for every element, in file order, a few planes
    // (about kChunkBytes of doubles) at a time.
    template <typename Fn>
    Status forBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& n, Fn&& fn) {
        const uint64_t plane = uint64_t(n[kX]) * n[kY];
        if (plane == 0 || n[kZ] == 0) return Status::ok();
        const uint32_t step = uint32_t(std::max<uint64_t>(1, kChunkBytes / (plane * sizeof(double))));
        for (uint32_t c0 = lo[kZ]; c0 < lo[kZ] + n[kZ]; c0 += step) {
            const uint32_t cn = std::min(step, lo[kZ] + n[kZ] - c0);
            const std::array<uint32_t, 3> from{lo[kX], lo[kY], c0}, len{n[kX], n[kY], cn};
            size_t start[3], count[3];
            for (int d = 0; d < 3; ++d) {
                const int a = axisOfDim[d];
                start[d] = reversed[a] ? dimLen[d] - from[a] - len[a] : from[a];
                count[d] = len[a];
            }
            buffer.resize(size_t(plane) * cn);
            const int rc = nc_get_vara_double(nc, var, start, count, buffer.data());
            if (rc != NC_NOERR) return ncStatus(rc, "cannot read variable '" + varName + "' of '" + path + "'");
            size_t i = 0;
            size_t f[3];
            for (f[0] = start[0]; f[0] < start[0] + count[0]; ++f[0])
                for (f[1] = start[1]; f[1] < start[1] + count[1]; ++f[1])
                    for (f[2] = start[2]; f[2] < start[2] + count[2]; ++f[2]) {
                        uint32_t v[3];
                        for (int d = 0; d < 3; ++d) {
                            const int a = axisOfDim[d];
                            v[a] = uint32_t(reversed[a] ? dimLen[d] - 1 - f[d] : f[d]);
                        }
                        QS_RETURN_IF_ERROR(fn(v[kX] - lo[kX], v[kY] - lo[kY], v[kZ] - lo[kZ], buffer[i++], f));
                    }
        }
        return Status::ok();
    }

    std::string where(const size_t* f) const {
        return "(" + dimName[0] + "=" + std::to_string(f[0]) + ", " + dimName[1] + "=" + std::to_string(f[1]) + ", " +
               dimName[2] + "=" + std::to_string(f[2]) + ")";
    }

    // Class value of a raw value that is not nodata.
    Status classValue(double raw, const size_t* f, uint32_t& out) const {
        double v = raw * scale + offset;
        if (tolerance && std::isfinite(v)) v = std::nearbyint((v - qOrigin) / qStep);
        if (!std::isfinite(v) || v != std::floor(v))
            return {ErrorCode::kInvalidArgument, "variable '" + varName + "' holds the non-integral value " +
                                                     numberText(v) + " at " + where(f) +
                                                     ": only class (integer-coded) variables can be imported as "
                                                     "they are; a scalar field needs a tolerance (qs convert "
                                                     "--attr-tolerance " + varName + "=T)"};
        if (v < 0 || v > 4294967295.0)
            return {ErrorCode::kInvalidArgument, "variable '" + varName + "' holds the value " + numberText(v) + " at " +
                                                     where(f) + ", outside 0..4294967295"};
        out = uint32_t(v);
        return Status::ok();
    }

    Status findVariable(const std::string& wanted);
    Status findAxes();
    Status readCoordinates(std::array<double, 3>& origin, std::array<double, 3>& spacing, std::array<bool, 3>& have,
                           json& coordinates);
    Status scanValues();
    void readFlags();
    Status checkSize(const NetcdfImportOptions& options) const;
};

// Before anything is allocated or read: the dimensions a file declares are only a
// header. A plane buffer beyond half the machine's memory is refused, and so are more
// voxels per byte of file than compression can give (a few KB declaring 10^15 voxels),
// which would otherwise be scanned value by value.
Status NetcdfSource::Impl::checkSize(const NetcdfImportOptions& options) const {
    const std::string what = "variable '" + varName + "' " + dimsText() + " of '" + path + "' declares " +
                             std::to_string(dimLen[0]) + " x " + std::to_string(dimLen[1]) + " x " +
                             std::to_string(dimLen[2]) + " values";
    const uint64_t plane = uint64_t(axisLen(kX)) * axisLen(kY);  // each < 2^32: no overflow in 64 bits
    const uint64_t planeBytes = plane > UINT64_MAX / sizeof(double) ? UINT64_MAX : plane * sizeof(double);
    const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
    const uint64_t memory = pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : uint64_t(1) << 34;
    if (planeBytes > memory / 2)
        return {ErrorCode::kLimitExceeded, what + ": one z plane needs a buffer of " + std::to_string(planeBytes) +
                                               " bytes, more than half of this machine's memory (" +
                                               std::to_string(memory) + " bytes)"};
    struct stat st;
    const uint64_t fileBytes = ::stat(path.c_str(), &st) == 0 ? uint64_t(st.st_size) : 0;
    __extension__ using u128 = unsigned __int128;  // GCC and Clang; -Wpedantic knows it as an extension
    const u128 voxels = u128(dimLen[0]) * dimLen[1] * dimLen[2];
    const u128 allowed = u128(fileBytes) * options.maxVoxelsPerByte + kNetcdfBaseVoxels;
    if (voxels > allowed)
        return {ErrorCode::kLimitExceeded, what + " in a file of " + std::to_string(fileBytes) +
                                               " bytes: more than " + std::to_string(options.maxVoxelsPerByte) +
                                               " values per byte, beyond what compression gives (raise the limit "
                                               "with --max-voxels-per-byte for a file that is trusted)"};
    return Status::ok();
}

Status NetcdfSource::Impl::findVariable(const std::string& wanted) {
    int nvars = 0;
    nc_inq_nvars(nc, &nvars);
    std::vector<std::string> candidates;
    for (int v = 0; v < nvars; ++v) {
        char name[NC_MAX_NAME + 1];
        int ndims = 0;
        nc_inq_varname(nc, v, name);
        nc_inq_varndims(nc, v, &ndims);
        if (ndims == 3) candidates.push_back(name);
    }
    auto list = [&] {
        std::string s;
        for (const auto& c : candidates) s += (s.empty() ? "" : ", ") + c;
        return s.empty() ? std::string("none") : s;
    };
    std::string name = wanted;
    if (name.empty()) {
        if (candidates.size() != 1)
            return {ErrorCode::kInvalidArgument, "'" + path + "' has " + std::to_string(candidates.size()) +
                                                     " 3D variables (" + list() + "): choose one with --var"};
        name = candidates[0];
    }
    if (nc_inq_varid(nc, name.c_str(), &var) != NC_NOERR)
        return {ErrorCode::kNotFound, "variable '" + name + "' not found in '" + path + "' (3D variables: " + list() + ")"};
    varName = name;
    int ndims = 0;
    int dims[NC_MAX_VAR_DIMS];
    nc_inq_var(nc, var, nullptr, &varType, &ndims, dims, nullptr);
    std::string names;
    for (int d = 0; d < ndims; ++d) {
        char dn[NC_MAX_NAME + 1];
        nc_inq_dimname(nc, dims[d], dn);
        names += (d ? ", " : "") + std::string(dn);
        if (d < 3) {
            dimName[size_t(d)] = dn;
            nc_inq_dimlen(nc, dims[d], &dimLen[size_t(d)]);
        }
    }
    if (ndims != 3)
        return {ErrorCode::kInvalidArgument, "variable '" + varName + "' has " + std::to_string(ndims) +
                                                 " dimension" + (ndims == 1 ? "" : "s") + " (" + names +
                                                 "); expected 3, e.g. (z, y, x)"};
    if (typeName(varType).empty())
        return {ErrorCode::kInvalidArgument, "variable '" + varName + "' is not numeric"};
    return Status::ok();
}

Status NetcdfSource::Impl::findAxes() {
    std::array<int, 3> dimOfAxis{-1, -1, -1};
    for (int d = 0; d < 3; ++d) {
        int cv = -1;
        if (nc_inq_varid(nc, dimName[size_t(d)].c_str(), &cv) != NC_NOERR) cv = -1;
        const int a = axisOf(nc, dimName[size_t(d)], cv);
        if (a < 0)
            return {ErrorCode::kInvalidArgument,
                    "cannot tell the axis order of variable '" + varName + "' " + dimsText() + ": dimension '" +
                        dimName[size_t(d)] +
                        "' is not x, y or z (name the dimensions x/y/z, or give their coordinate variables an "
                        "'axis' attribute)"};
        if (dimOfAxis[size_t(a)] >= 0)
            return {ErrorCode::kInvalidArgument, "cannot tell the axis order of variable '" + varName + "' " +
                                                     dimsText() + ": dimensions '" +
                                                     dimName[size_t(dimOfAxis[size_t(a)])] + "' and '" +
                                                     dimName[size_t(d)] + "' are both the " + kAxisNames[a] + " axis"};
        dimOfAxis[size_t(a)] = d;
        axisOfDim[size_t(d)] = a;
    }
    for (size_t d = 0; d < 3; ++d)
        if (dimLen[d] == 0 || dimLen[d] > 0xFFFFFFFFu)
            return {ErrorCode::kInvalidArgument, "dimension '" + dimName[d] + "' of variable '" + varName +
                                                     "' has length " + std::to_string(dimLen[d])};
    return Status::ok();
}

Status NetcdfSource::Impl::readCoordinates(std::array<double, 3>& origin, std::array<double, 3>& spacing,
                                           std::array<bool, 3>& have, json& coordinates) {
    for (int d = 0; d < 3; ++d) {
        const int a = axisOfDim[size_t(d)];
        const std::string& dn = dimName[size_t(d)];
        origin[size_t(a)] = 0, spacing[size_t(a)] = 1, have[size_t(a)] = false;
        int cv = -1, ndims = 0;
        if (nc_inq_varid(nc, dn.c_str(), &cv) != NC_NOERR || nc_inq_varndims(nc, cv, &ndims) != NC_NOERR ||
            ndims != 1) {
            if (a == kZ) depth = lower(dn) == "depth";
            continue;
        }
        nc_type ct;
        nc_inq_vartype(nc, cv, &ct);
        coordinates[kAxisNames[a]] = {{"name", dn}, {"type", typeName(ct)},
                                      {"attributes", attributesJson(nc, cv, {"_FillValue"})}};
        if (a == kZ) {
            const auto positive = textAttribute(nc, cv, "positive");
            const auto sn = textAttribute(nc, cv, "standard_name");
            depth = positive ? lower(*positive) == "down" : (sn && lower(*sn) == "depth") || lower(dn) == "depth";
        }
        const size_t n = dimLen[size_t(d)];
        std::vector<double> c(n);
        const int rc = nc_get_var_double(nc, cv, c.data());
        if (rc != NC_NOERR) return ncStatus(rc, "cannot read coordinate variable '" + dn + "'");
        if (n == 1) {
            notes.push_back("coordinate '" + dn + "' has one value: spacing 1 assumed");
            origin[size_t(a)] = c[0] - 0.5;
            have[size_t(a)] = true;
            continue;
        }
        const double step = (c[n - 1] - c[0]) / double(n - 1);
        if (!(std::abs(step) > 0) || !std::isfinite(step))
            return {ErrorCode::kInvalidArgument, "coordinate variable '" + dn + "' of variable '" + varName +
                                                     "' does not change (spacing 0)"};
        for (size_t i = 0; i + 1 < n; ++i) {
            const double s = c[i + 1] - c[i];
            if (std::abs(s - step) > 1e-6 * std::abs(step))
                return {ErrorCode::kInvalidArgument, "coordinate variable '" + dn + "' of variable '" + varName +
                                                         "' is not uniformly spaced (step " + numberText(s) +
                                                         " at index " + std::to_string(i) + ", mean step " +
                                                         numberText(step) + "): it cannot be a voxel grid axis"};
        }
        const double lo = std::min(c[0], c[n - 1]), hi = std::max(c[0], c[n - 1]), half = std::abs(step) / 2;
        spacing[size_t(a)] = std::abs(step);
        have[size_t(a)] = true;
        if (a == kZ && depth) {
            reversed[size_t(a)] = step > 0;  // voxel k grows upwards = towards smaller depth
            origin[size_t(a)] = hi + half;   // depth of the bottom face
        } else {
            reversed[size_t(a)] = step < 0;
            origin[size_t(a)] = lo - half;
        }
    }
    return Status::ok();
}

Status NetcdfSource::Impl::scanValues() {
    if (auto f = numberAttribute(nc, var, "_FillValue"))
        fill = (*f)[0];
    else
        fill = defaultFill(varType);
    if (auto m = numberAttribute(nc, var, "missing_value")) missing = (*m)[0];
    if (auto s = numberAttribute(nc, var, "scale_factor")) scale = (*s)[0];
    if (auto o = numberAttribute(nc, var, "add_offset")) offset = (*o)[0];
    uint32_t maxValue = 0;
    bool anyNodata = false;
    const uint32_t depthVoxels = axisLen(kZ);
    if (tolerance) {
        // The grid of the codes: from the smallest value, step twice the tolerance.
        if (!(*tolerance > 0) || !std::isfinite(*tolerance))
            return {ErrorCode::kInvalidArgument, "variable '" + varName + "': the tolerance must be a positive number"};
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        QS_RETURN_IF_ERROR(forPlanes(0, depthVoxels, [&](uint32_t, uint32_t, uint32_t, double raw, const size_t*) {
            const double v = raw * scale + offset;
            if (!isNodata(raw) && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
            return Status::ok();
        }));
        qStep = 2 * *tolerance;
        qOrigin = std::isfinite(lo) ? lo : 0.0;
        if (std::isfinite(hi) && (hi - qOrigin) / qStep > 4294967294.0)
            return {ErrorCode::kInvalidArgument, "variable '" + varName + "': values from " + numberText(lo) + " to " +
                                                     numberText(hi) + " need more than 2^32 - 1 steps of " +
                                                     numberText(qStep) + ": choose a larger tolerance"};
        notes.push_back("variable '" + varName + "' quantised to steps of " + numberText(qStep) + " from " +
                        numberText(qOrigin) + " (every value within " + numberText(*tolerance) + ")");
    }
    QS_RETURN_IF_ERROR(forPlanes(0, depthVoxels, [&](uint32_t, uint32_t, uint32_t, double raw, const size_t* f) {
        if (isNodata(raw)) {
            anyNodata = true;
            sawNaN |= std::isnan(raw);
            return Status::ok();
        }
        uint32_t v;
        QS_RETURN_IF_ERROR(classValue(raw, f, v));
        maxValue = std::max(maxValue, v);
        return Status::ok();
    }));
    // Nodata: the fill value itself when it is a class value, else the type's maximum.
    std::optional<uint32_t> nodata;
    uint64_t top = maxValue;
    if (anyNodata) {
        const std::optional<double> candidate = fill ? fill : missing;
        if (candidate && *candidate >= 0 && *candidate <= 4294967295.0 && *candidate == std::floor(*candidate) &&
            scale == 1.0 && offset == 0.0 && !tolerance) {
            nodata = uint32_t(*candidate);
            top = std::max<uint64_t>(top, *nodata);
        } else {
            const uint64_t typeMax = maxValue < 0xFF ? 0xFF : maxValue < 0xFFFF ? 0xFFFF : 0xFFFFFFFFull;
            if (maxValue == 0xFFFFFFFFu)
                return {ErrorCode::kInvalidArgument, "variable '" + varName +
                                                         "' uses every 32-bit value: no value is left for nodata"};
            nodata = uint32_t(typeMax);
            top = typeMax;
        }
        notes.push_back("nodata (NaN and fill values) stored as " + std::to_string(*nodata));
    }
    desc.type = top <= 0xFF ? AttrType::kU8 : top <= 0xFFFF ? AttrType::kU16 : AttrType::kU32;
    desc.nodata = nodata;
    desc.dims = {axisLen(kX), axisLen(kY), depthVoxels};
    return checkDims(desc.dims, desc.type);
}

void NetcdfSource::Impl::readFlags() {
    const auto values = numberAttribute(nc, var, "flag_values");
    const auto meanings = textAttribute(nc, var, "flag_meanings");
    if (!values || !meanings) return;
    std::istringstream ss(*meanings);
    std::vector<std::string> words{std::istream_iterator<std::string>(ss), std::istream_iterator<std::string>()};
    if (words.size() != values->size()) {
        notes.push_back("flag_values (" + std::to_string(values->size()) + ") and flag_meanings (" +
                        std::to_string(words.size()) + ") of '" + varName + "' differ in length: unit names not read");
        return;
    }
    for (size_t i = 0; i < words.size(); ++i) {
        const double v = (*values)[i] * scale + offset;
        if (!(v >= 0 && v <= 4294967295.0 && v == std::floor(v))) continue;
        if (desc.nodata && uint32_t(v) == *desc.nodata) continue;
        attributes.set({uint32_t(v), words[i], defaultAttributeColour(uint32_t(v)), {}});
    }
}

NetcdfSource::NetcdfSource() : mImpl(std::make_unique<Impl>()) {}
NetcdfSource::~NetcdfSource() = default;
const VolumeDesc& NetcdfSource::desc() const { return mImpl->desc; }
const std::optional<Georeference>& NetcdfSource::georef() const { return mImpl->georef; }
const AttributeTable& NetcdfSource::attributes() const { return mImpl->attributes; }
const std::string& NetcdfSource::layoutJson() const { return mImpl->layout; }
const std::vector<std::string>& NetcdfSource::notes() const { return mImpl->notes; }
std::pair<double, double> NetcdfSource::quantization() const {
    return mImpl->tolerance ? std::pair(mImpl->qStep, mImpl->qOrigin) : std::pair(1.0, 0.0);
}

Expected<std::unique_ptr<NetcdfSource>> NetcdfSource::open(const std::string& path, const NetcdfImportOptions& options) {
    std::unique_ptr<NetcdfSource> src(new NetcdfSource());
    Impl& m = *src->mImpl;
    m.path = path;
    // nc_open of a FIFO would wait for a writer; a device is not a NetCDF file.
    QS_RETURN_IF_ERROR(checkRegularFile(path, "NetCDF file"));
    const int rc = nc_open(path.c_str(), NC_NOWRITE, &m.nc);
    if (rc != NC_NOERR) {
        m.nc = -1;
        return ncStatus(rc, "cannot open '" + path + "' as NetCDF");
    }
    QS_RETURN_IF_ERROR(m.findVariable(options.variable));
    m.tolerance = options.tolerance;
    QS_RETURN_IF_ERROR(m.findAxes());
    QS_RETURN_IF_ERROR(m.checkSize(options));
    std::array<double, 3> origin{}, spacing{};
    std::array<bool, 3> have{};
    json coordinates = json::object();
    QS_RETURN_IF_ERROR(m.readCoordinates(origin, spacing, have, coordinates));
    QS_RETURN_IF_ERROR(m.scanValues());
    m.readFlags();

    // CRS from the grid mapping variable.
    json crsJson;
    int crsVar = -1;
    if (auto gm = textAttribute(m.nc, m.var, "grid_mapping")) {
        if (nc_inq_varid(m.nc, gm->c_str(), &crsVar) != NC_NOERR) {
            m.notes.push_back("grid_mapping variable '" + *gm + "' not found: no CRS");
            crsVar = -1;
        }
    } else if (nc_inq_varid(m.nc, "crs", &crsVar) != NC_NOERR) {
        crsVar = -1;
    }
    if (have[kX] || have[kY] || have[kZ]) {
        Georeference g = Georeference::fromOriginSpacing(origin, spacing, 0.0,
                                                         m.depth ? VerticalAxis::kDown : VerticalAxis::kUp);
        for (int a = 0; a < 3; ++a)
            if (!have[size_t(a)])
                m.notes.push_back(std::string("no coordinate variable for the ") + kAxisNames[a] +
                                  " axis: voxel indices used (origin 0, spacing 1)");
        if (crsVar >= 0) {
            if (auto e = parseEpsg(m.nc, crsVar)) g.epsg = *e;
            if (auto w = textAttribute(m.nc, crsVar, "crs_wkt"))
                g.wkt = *w;
            else if (auto s = textAttribute(m.nc, crsVar, "spatial_ref"))
                g.wkt = *s;
        }
        const int xDim = [&] {
            for (int d = 0; d < 3; ++d)
                if (m.axisOfDim[size_t(d)] == kX) return d;
            return 0;
        }();
        int xv = -1;
        if (nc_inq_varid(m.nc, m.dimName[size_t(xDim)].c_str(), &xv) == NC_NOERR)
            if (auto u = textAttribute(m.nc, xv, "units")) g.linearUnit = linearUnitName(*u);
        for (int v : {crsVar, m.var})
            if (v >= 0)
                if (auto vd = textAttribute(m.nc, v, "vertical_datum")) g.verticalDatum = *vd;
        m.georef = g;
    }
    if (crsVar >= 0) {
        char name[NC_MAX_NAME + 1];
        nc_inq_varname(m.nc, crsVar, name);
        crsJson = {{"name", name}, {"attributes", attributesJson(m.nc, crsVar, {})}};
    }
    json layout = {{"variable", m.varName},
                   {"type", typeName(m.varType)},
                   {"dimensions", m.dimName},
                   {"axes", {kAxisNames[m.axisOfDim[0]], kAxisNames[m.axisOfDim[1]], kAxisNames[m.axisOfDim[2]]}},
                   {"reversed", m.reversed},
                   {"z_positive", m.depth ? "down" : "up"},
                   {"attributes", attributesJson(m.nc, m.var,
                                                 {"_FillValue", "missing_value", "scale_factor", "add_offset",
                                                  "flag_values", "flag_meanings", "grid_mapping"})},
                   {"coordinates", coordinates},
                   {"global_attributes", attributesJson(m.nc, NC_GLOBAL, {})}};
    // How nodata is written back: the _FillValue, else NaN when the data used NaN.
    if (auto f = numberAttribute(m.nc, m.var, "_FillValue"))
        layout["fill_value"] = std::isnan((*f)[0]) ? json("NaN") : json((*f)[0]);
    else if (m.sawNaN)
        layout["fill_value"] = "NaN";
    if (m.scale != 1.0 || m.offset != 0.0) layout["packing"] = {m.scale, m.offset};
    // Quantised codes: the export writes code x step + origin (in the variable's type).
    if (m.tolerance) layout["quantized"] = {{"step", m.qStep}, {"origin", m.qOrigin}, {"tolerance", *m.tolerance}};
    if (!crsJson.is_null()) layout["crs"] = crsJson;
    m.layout = layout.dump();
    return src;
}

Status NetcdfSource::read(uint32_t z0, uint32_t nz, void* out) {
    const Dims& d = mImpl->desc.dims;
    if (uint64_t(z0) + nz > d.d) return {ErrorCode::kOutOfRange, "planes beyond the NetCDF variable's depth"};
    return readBox({0, 0, z0}, {d.w, d.h, nz}, out);
}

Status NetcdfSource::readBox(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& n, void* out) {
    Impl& m = *mImpl;
    const Dims& d = m.desc.dims;
    if (uint64_t(lo[0]) + n[0] > d.w || uint64_t(lo[1]) + n[1] > d.h || uint64_t(lo[2]) + n[2] > d.d)
        return {ErrorCode::kOutOfRange, "box beyond the NetCDF variable '" + m.varName + "'"};
    const uint32_t fillValue = m.desc.nodata.value_or(0);
    const AttrType type = m.desc.type;
    auto* bytes = static_cast<uint8_t*>(out);
    return m.forBox(lo, n, [&](uint32_t x, uint32_t y, uint32_t z, double raw, const size_t* f) {
        uint32_t v = fillValue;
        if (!m.isNodata(raw)) QS_RETURN_IF_ERROR(m.classValue(raw, f, v));
        if (m.desc.nodata && !m.isNodata(raw) && v == *m.desc.nodata)
            return Status(ErrorCode::kInvalidArgument, "variable '" + m.varName + "' changed while it was read");
        const uint64_t i = (uint64_t(z) * n[1] + y) * n[0] + x;
        switch (type) {
            case AttrType::kU8: bytes[i] = uint8_t(v); break;
            case AttrType::kU16: reinterpret_cast<uint16_t*>(bytes)[i] = uint16_t(v); break;
            case AttrType::kU32: reinterpret_cast<uint32_t*>(bytes)[i] = v; break;
        }
        return Status::ok();
    });
}

// --- Export ---------------------------------------------------------------------------

namespace {

// Closes a netCDF id on every path out of writeNetcdf.
struct NcHandle {
    int id = -1;
    ~NcHandle() {
        if (id >= 0) nc_close(id);
    }
    int close() {
        const int rc = nc_close(id);
        id = -1;
        return rc;
    }
};

nc_type defaultType(AttrType t) {
    switch (t) {
        case AttrType::kU8: return NC_UBYTE;
        case AttrType::kU16: return NC_USHORT;
        case AttrType::kU32: return NC_UINT;
    }
    return NC_UINT;
}

}  // namespace

Expected<std::vector<NetcdfVariableShape>> listNetcdfVariables(const std::string& path) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "NetCDF file"));
    NcHandle nc;
    const int rc = nc_open(path.c_str(), NC_NOWRITE, &nc.id);
    if (rc != NC_NOERR) {
        nc.id = -1;
        return ncStatus(rc, "cannot open '" + path + "' as NetCDF");
    }
    int nvars = 0;
    nc_inq_nvars(nc.id, &nvars);
    std::vector<NetcdfVariableShape> out;
    for (int v = 0; v < nvars; ++v) {
        int ndims = 0, dims[NC_MAX_VAR_DIMS];
        nc_inq_varndims(nc.id, v, &ndims);
        if (ndims != 3) continue;
        char name[NC_MAX_NAME + 1];
        nc_inq_varname(nc.id, v, name);
        nc_inq_vardimid(nc.id, v, dims);
        NetcdfVariableShape s;
        s.name = name;
        for (int d = 0; d < 3; ++d) {
            char dn[NC_MAX_NAME + 1];
            size_t len = 0;
            nc_inq_dimname(nc.id, dims[d], dn);
            nc_inq_dimlen(nc.id, dims[d], &len);
            s.dimensions[size_t(d)] = dn;
            s.lengths[size_t(d)] = len;
        }
        out.push_back(std::move(s));
    }
    return out;
}

Status writeNetcdf(const std::string& path, SlabSource& source, const std::optional<Georeference>& georef,
                   const AttributeTable& attributes, const NetcdfWriteOptions& options) {
    NetcdfVariableOut v;
    v.source = &source;
    v.attributes = attributes;
    v.layoutJson = options.layoutJson;
    v.name = options.variable;
    return writeNetcdfVariables(path, {v}, georef, options);
}

namespace {

// One variable of writeNetcdfVariables: its recorded layout read, and its netCDF id.
struct VariablePlan {
    const NetcdfVariableOut* in = nullptr;
    json layout;
    std::string varName;
    nc_type varType = NC_UINT;
    std::optional<double> fill;
    double scale = 1.0, offset = 0.0;
    double qStep = 0.0, qOrigin = 0.0;  // quantised codes (layout "quantized"): value = code x step + origin
    int varId = -1;
};

}  // namespace

Status writeNetcdfVariables(const std::string& path, const std::vector<NetcdfVariableOut>& variables,
                            const std::optional<Georeference>& georef, const NetcdfWriteOptions& options) {
    if (variables.empty()) return {ErrorCode::kInvalidArgument, "no variable to write to '" + path + "'"};
    std::vector<VariablePlan> plans(variables.size());
    for (size_t i = 0; i < variables.size(); ++i) {
        VariablePlan& p = plans[i];
        p.in = &variables[i];
        const VolumeDesc& d = p.in->source->desc();
        const VolumeDesc& d0 = variables[0].source->desc();
        if (!(d.dims == d0.dims))
            return {ErrorCode::kInvalidArgument, "variable '" + p.in->name + "' is not on the grid of '" +
                                                     variables[0].name + "': one NetCDF file holds one grid here"};
        p.layout = json::object();
        if (!p.in->layoutJson.empty()) {
            p.layout = json::parse(p.in->layoutJson, nullptr, false);
            if (p.layout.is_discarded() || !p.layout.is_object())
                return {ErrorCode::kParseError, "the recorded NetCDF layout is not a JSON object"};
        }
    }
    const json& layout = plans[0].layout;
    auto getFrom = [](const json& l, const char* key, auto fallback) {
        using T = decltype(fallback);
        if (l.contains(key)) {
            try {
                return l[key].template get<T>();
            } catch (const json::exception&) {
            }
        }
        return fallback;
    };
    auto get = [&](const char* key, auto fallback) { return getFrom(layout, key, fallback); };
    const VolumeDesc& desc = variables[0].source->desc();
    const auto dimNames = get("dimensions", std::vector<std::string>{"z", "y", "x"});
    const auto axesText = get("axes", std::vector<std::string>{"z", "y", "x"});
    const auto reversed = get("reversed", std::vector<bool>{false, false, false});
    const bool depth = layout.contains("z_positive") ? get("z_positive", std::string("up")) == "down"
                                                     : georef && georef->vertical == VerticalAxis::kDown;
    if (dimNames.size() != 3 || axesText.size() != 3 || reversed.size() != 3)
        return {ErrorCode::kParseError, "the recorded NetCDF layout does not describe three dimensions"};
    for (VariablePlan& p : plans) {
        const VolumeDesc& d = p.in->source->desc();
        p.varName = getFrom(p.layout, "variable", p.in->name);
        p.varType = typeFromName(getFrom(p.layout, "type", std::string())).value_or(defaultType(d.type));
        if (p.layout.contains("fill_value")) {
            const json& f = p.layout["fill_value"];
            p.fill = f.is_number() ? f.get<double>() : std::numeric_limits<double>::quiet_NaN();
        } else if (d.nodata) {
            p.fill = double(*d.nodata);
        }
        if (p.layout.contains("packing") && p.layout["packing"].is_array() && p.layout["packing"].size() == 2)
            p.scale = p.layout["packing"][0].get<double>(), p.offset = p.layout["packing"][1].get<double>();
        if (p.layout.contains("quantized") && p.layout["quantized"].is_object()) {
            p.qStep = p.layout["quantized"].value("step", 0.0);
            p.qOrigin = p.layout["quantized"].value("origin", 0.0);
        }
    }
    std::array<int, 3> axisOfDim{};
    for (int d = 0; d < 3; ++d) {
        const auto it = std::find(std::begin(kAxisNames), std::end(kAxisNames), axesText[size_t(d)]);
        if (it == std::end(kAxisNames)) return {ErrorCode::kParseError, "unknown axis '" + axesText[size_t(d)] + "'"};
        axisOfDim[size_t(d)] = int(it - std::begin(kAxisNames));
    }
    const std::array<uint32_t, 3> axisLen{desc.dims.w, desc.dims.h, desc.dims.d};
    // Cell centres per axis in voxel order, from the georeference (axis-aligned only).
    std::array<std::vector<double>, 3> centres;
    if (georef) {
        const auto& a = georef->voxelToCrs;
        QS_RETURN_IF_ERROR(columnGeotransform(*georef).status());
        if (a[1] != 0 || a[4] != 0 || a[8] != 0 || a[9] != 0)
            return {ErrorCode::kUnsupported,
                    "the georeference is rotated: CF coordinate variables cannot express it"};
        const std::array<std::pair<double, double>, 3> line{{{a[3], a[0]}, {a[7], a[5]}, {a[11], a[10]}}};
        for (int ax = 0; ax < 3; ++ax) {
            centres[size_t(ax)].resize(axisLen[size_t(ax)]);
            // With a depth axis the map already gives depths (its z spacing is negative).
            for (uint32_t i = 0; i < axisLen[size_t(ax)]; ++i)
                centres[size_t(ax)][i] = line[size_t(ax)].first + (i + 0.5) * line[size_t(ax)].second;
        }
    }

    QS_ASSIGN_OR_RETURN(AtomicOutput file, AtomicOutput::create(path));
    NcHandle nc;
    int rc = nc_create(file.path().c_str(), NC_CLOBBER | NC_NETCDF4, &nc.id);
    if (rc != NC_NOERR) return ncWriteStatus(rc, "cannot create '" + path + "'", path);
    auto check = [&](int code, const std::string& what) {
        return code == NC_NOERR ? Status::ok() : ncWriteStatus(code, what, path);
    };
    std::array<int, 3> dimIds{}, coordIds{-1, -1, -1};
    const json coords = layout.value("coordinates", json::object());
    const std::array<const char*, 3> standardNames{"projection_x_coordinate", "projection_y_coordinate",
                                                   depth ? "depth" : "height"};
    for (int d = 0; d < 3; ++d) {
        const int ax = axisOfDim[size_t(d)];
        QS_RETURN_IF_ERROR(check(nc_def_dim(nc.id, dimNames[size_t(d)].c_str(), axisLen[size_t(ax)], &dimIds[size_t(d)]),
                                 "cannot define dimension '" + dimNames[size_t(d)] + "'"));
        if (!georef) continue;
        const json c = coords.value(kAxisNames[ax], json::object());
        const nc_type ct = typeFromName(c.value("type", std::string("double"))).value_or(NC_DOUBLE);
        QS_RETURN_IF_ERROR(check(nc_def_var(nc.id, dimNames[size_t(d)].c_str(), ct, 1, &dimIds[size_t(d)],
                                            &coordIds[size_t(d)]),
                                 "cannot define coordinate variable '" + dimNames[size_t(d)] + "'"));
        const int cv = coordIds[size_t(d)];
        const std::string axisUpper(1, char(std::toupper(kAxisNames[ax][0])));
        const std::string units = georef->linearUnit == "metre" ? "m" : georef->linearUnit;
        json attrs = {{"axis", axisUpper}, {"standard_name", standardNames[size_t(ax)]}, {"units", units}};
        if (ax == kZ) attrs["positive"] = depth ? "down" : "up";
        if (c.contains("attributes")) attrs.update(c["attributes"]);
        QS_RETURN_IF_ERROR(putAttributes(nc.id, cv, attrs));
    }
    // Global attributes: those of the imported file (title, institution, history...), and
    // the conventions the output follows when the original named none.
    json globals = layout.value("global_attributes", json::object());
    if (!globals.is_object()) globals = json::object();
    if (!globals.contains("Conventions")) globals["Conventions"] = "CF-1.8";
    QS_RETURN_IF_ERROR(putAttributes(nc.id, NC_GLOBAL, globals));
    int crsId = -1;
    if (georef && (georef->epsg || !georef->wkt.empty())) {
        const json crs = layout.value("crs", json::object());
        const std::string crsName = crs.value("name", std::string("crs"));
        QS_RETURN_IF_ERROR(check(nc_def_var(nc.id, crsName.c_str(), NC_INT, 0, nullptr, &crsId),
                                 "cannot define the grid mapping variable"));
        // The CF grid mapping (§5.6): what the imported file had, completed from PROJ with
        // grid_mapping_name and its parameters, crs_wkt and (GDAL's name) spatial_ref.
        json attrs = crs.value("attributes", json::object());
        if (georef->epsg) attrs["epsg_code"] = int(georef->epsg);
        // A CRS PROJ does not know (an EPSG code missing from its database) keeps the code
        // and the georeference's WKT only.
        const Expected<CrsExport> e = exportCrs(*georef);
        if (e && !e->cfGridMappingName.empty() &&
            attrs.value("grid_mapping_name", e->cfGridMappingName) == e->cfGridMappingName) {
            attrs["grid_mapping_name"] = e->cfGridMappingName;
            for (const auto& [name, values] : e->cfNumbers)
                if (!attrs.contains(name)) attrs[name] = values;
            for (const auto& [name, text] : e->cfText)
                if (!attrs.contains(name)) attrs[name] = text;
        }
        const std::string wkt = e ? e->wkt : georef->wkt;
        if (!attrs.contains("crs_wkt") && (attrs.contains("spatial_ref") || !wkt.empty()))
            attrs["crs_wkt"] = attrs.contains("spatial_ref") ? attrs["spatial_ref"] : json(wkt);
        if (!attrs.contains("spatial_ref") && attrs.contains("crs_wkt")) attrs["spatial_ref"] = attrs["crs_wkt"];
        QS_RETURN_IF_ERROR(putAttributes(nc.id, crsId, attrs));
    }
    // Chunks: a slab of chunkPlanes voxel planes is a whole number of chunk rows, so each
    // write fills its chunks completely and the cache (two slabs) never reads one back.
    const Dims& dims = desc.dims;
    const uint32_t step = std::max<uint32_t>(1, std::min(options.chunkPlanes, dims.d));
    for (VariablePlan& p : plans) {
        const VolumeDesc& vdesc = p.in->source->desc();
        QS_RETURN_IF_ERROR(check(nc_def_var(nc.id, p.varName.c_str(), p.varType, 3, dimIds.data(), &p.varId),
                                 "cannot define variable '" + p.varName + "'"));
        const int varId = p.varId;
        std::array<size_t, 3> chunk{};
        for (int d = 0; d < 3; ++d) {
            const int ax = axisOfDim[size_t(d)];
            chunk[size_t(d)] = ax == kZ ? step : std::min<size_t>(axisLen[size_t(ax)], 256);
        }
        QS_RETURN_IF_ERROR(check(nc_def_var_chunking(nc.id, varId, NC_CHUNKED, chunk.data()), "cannot set chunking"));
        {
            size_t typeSize = 8;
            nc_inq_type(nc.id, p.varType, nullptr, &typeSize);
            const uint64_t slabBytes = dims.columns() * step * typeSize;
            const uint64_t chunks = (uint64_t(dims.w + 255) / 256) * ((dims.h + 255) / 256);
            QS_RETURN_IF_ERROR(check(nc_set_var_chunk_cache(nc.id, varId, size_t(std::min<uint64_t>(2 * slabBytes + (1 << 20), uint64_t(1) << 30)),
                                                            size_t(4 * chunks + 1), 1.0f),
                                     "cannot set the chunk cache"));
        }
        if (options.deflateLevel > 0)
            QS_RETURN_IF_ERROR(check(nc_def_var_deflate(nc.id, varId, 1, 1, options.deflateLevel), "cannot set deflate"));
        if (p.fill)
            QS_RETURN_IF_ERROR(check(nc_put_att_double(nc.id, varId, "_FillValue", p.varType, 1, &*p.fill), "_FillValue"));
        if (p.scale != 1.0 || p.offset != 0.0) {
            QS_RETURN_IF_ERROR(check(nc_put_att_double(nc.id, varId, "scale_factor", NC_DOUBLE, 1, &p.scale), "scale_factor"));
            QS_RETURN_IF_ERROR(check(nc_put_att_double(nc.id, varId, "add_offset", NC_DOUBLE, 1, &p.offset), "add_offset"));
        }
        if (crsId >= 0) {
            char name[NC_MAX_NAME + 1];
            nc_inq_varname(nc.id, crsId, name);
            QS_RETURN_IF_ERROR(check(nc_put_att_text(nc.id, varId, "grid_mapping", std::strlen(name), name), "grid_mapping"));
        }
        if (!p.in->attributes.empty()) {
            std::vector<double> values;
            std::string meanings;
            for (const AttributeInfo& a : p.in->attributes.entries()) {
                if (vdesc.nodata && a.value == *vdesc.nodata) continue;
                std::string word = a.name.empty() ? "class_" + std::to_string(a.value) : a.name;
                for (char& ch : word)
                    if (std::isspace(static_cast<unsigned char>(ch))) ch = '_';
                values.push_back((double(a.value) - p.offset) / p.scale);
                meanings += (meanings.empty() ? "" : " ") + word;
            }
            if (!values.empty()) {
                QS_RETURN_IF_ERROR(check(nc_put_att_double(nc.id, varId, "flag_values", p.varType, values.size(), values.data()),
                                         "flag_values"));
                QS_RETURN_IF_ERROR(
                    check(nc_put_att_text(nc.id, varId, "flag_meanings", meanings.size(), meanings.c_str()), "flag_meanings"));
            }
        }
        json attrs = p.layout.value("attributes", json::object());
        if (!p.in->units.empty() && attrs.is_object() && !attrs.contains("units")) attrs["units"] = p.in->units;
        QS_RETURN_IF_ERROR(putAttributes(nc.id, varId, attrs));
    }
    QS_RETURN_IF_ERROR(check(nc_enddef(nc.id), "cannot finish the definitions of '" + path + "'"));

    for (int d = 0; d < 3 && georef; ++d) {
        const int ax = axisOfDim[size_t(d)];
        std::vector<double> c = centres[size_t(ax)];
        if (reversed[size_t(ax)]) std::reverse(c.begin(), c.end());
        QS_RETURN_IF_ERROR(check(nc_put_var_double(nc.id, coordIds[size_t(d)], c.data()),
                                 "cannot write coordinate variable '" + dimNames[size_t(d)] + "'"));
    }
    // Data, variable by variable, slab by slab in voxel z order.
    const uint64_t plane = dims.columns();
    const uint64_t totalVoxels = dims.voxels() * plans.size();
    if (options.progress) options.progress(0, totalVoxels);
    for (size_t vi = 0; vi < plans.size(); ++vi) {
        const VariablePlan& p = plans[vi];
        const VolumeDesc& vdesc = p.in->source->desc();
        const int varId = p.varId;
        const std::string& varName = p.varName;
        const std::optional<double>& fill = p.fill;
        const double scale = p.scale, offset = p.offset;
        auto value0 = [&](uint32_t code) { return p.qStep > 0 ? code * p.qStep + p.qOrigin : double(code); };
        VolumeDesc slabDesc = vdesc;
        std::vector<uint8_t> slab, flipped;
        std::vector<double> values;
        // Values go in as they are (netcdf-c converts to the variable's type) unless they
        // need packing or a nodata that differs from the fill value; in the file's (z, y, x)
        // order with x and y ascending only z may need its planes reversed.
        const bool identity = scale == 1.0 && offset == 0.0 && p.qStep == 0 &&
                              (!fill || !vdesc.nodata || *fill == double(*vdesc.nodata));
        const bool voxelOrder = axisOfDim[0] == kZ && axisOfDim[1] == kY && axisOfDim[2] == kX && !reversed[kX] &&
                                !reversed[kY];
        const size_t ab = attrBytes(vdesc.type);
        for (uint32_t z0 = 0; z0 < dims.d; z0 += step) {
            const uint32_t nz = std::min(step, dims.d - z0);
            slabDesc.dims.d = nz;
            slab.resize(size_t(plane) * nz * ab);
            QS_RETURN_IF_ERROR(p.in->source->read(z0, nz, slab.data()));
            const VolumeView view(slab.data(), slabDesc);
            size_t start[3], count[3];
            for (int d = 0; d < 3; ++d) {
                const int ax = axisOfDim[size_t(d)];
                if (ax == kZ) {
                    start[d] = reversed[kZ] ? dims.d - z0 - nz : z0;
                    count[d] = nz;
                } else {
                    start[d] = 0;
                    count[d] = axisLen[size_t(ax)];
                }
            }
            int rc2 = NC_NOERR;
            if (identity && voxelOrder) {
                const uint8_t* data = slab.data();
                if (reversed[kZ] && nz > 1) {
                    flipped.resize(slab.size());
                    for (uint32_t k = 0; k < nz; ++k)
                        std::memcpy(flipped.data() + size_t(nz - 1 - k) * plane * ab, slab.data() + size_t(k) * plane * ab,
                                    size_t(plane * ab));
                    data = flipped.data();
                }
                switch (vdesc.type) {
                    case AttrType::kU8: rc2 = nc_put_vara_uchar(nc.id, varId, start, count, data); break;
                    case AttrType::kU16:
                        rc2 = nc_put_vara_ushort(nc.id, varId, start, count, reinterpret_cast<const unsigned short*>(data));
                        break;
                    case AttrType::kU32:
                        rc2 = nc_put_vara_uint(nc.id, varId, start, count, reinterpret_cast<const unsigned int*>(data));
                        break;
                }
            } else {
                values.resize(size_t(plane) * nz);
                size_t i = 0, f[3];
                for (f[0] = start[0]; f[0] < start[0] + count[0]; ++f[0])
                    for (f[1] = start[1]; f[1] < start[1] + count[1]; ++f[1])
                        for (f[2] = start[2]; f[2] < start[2] + count[2]; ++f[2]) {
                            uint32_t v[3];
                            for (int d = 0; d < 3; ++d) {
                                const int ax = axisOfDim[size_t(d)];
                                v[ax] = uint32_t(reversed[size_t(ax)] ? axisLen[size_t(ax)] - 1 - f[d] : f[d]);
                            }
                            const uint32_t value = view.at(v[kX], v[kY], v[kZ] - z0);
                            values[i++] = vdesc.nodata && value == *vdesc.nodata && fill ? *fill
                                                                                          : (value0(value) - offset) / scale;
                        }
                rc2 = nc_put_vara_double(nc.id, varId, start, count, values.data());
            }
            QS_RETURN_IF_ERROR(check(rc2, "cannot write variable '" + varName + "' of '" + path + "'"));
            if (options.progress) options.progress(vi * dims.voxels() + uint64_t(z0 + nz) * plane, totalVoxels);
        }
    }
    // Closing writes what the chunk cache still holds of the variables.
    std::string names;
    for (const VariablePlan& p : plans) names += (names.empty() ? "'" : ", '") + p.varName + "'";
    QS_RETURN_IF_ERROR(check(nc.close(), "cannot finish writing variable" + std::string(plans.size() > 1 ? "s " : " ") +
                                             names + " of '" + path + "'"));
    return file.commit();
}

}  // namespace qs::convert
