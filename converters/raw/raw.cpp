#include "qs/convert/raw.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qs/atomic_file.h"
#include "qs/io.h"

namespace qs::convert {

using nlohmann::json;

std::string sidecarPathFor(const std::string& rawPath) {
    namespace fs = std::filesystem;
    const std::string a = rawPath + ".json";
    if (fs::exists(a)) return a;
    fs::path p(rawPath);
    const std::string b = (p.parent_path() / (p.stem().string() + ".json")).string();
    if (fs::exists(b)) return b;
    return a;
}

Expected<RawSidecar> parseSidecar(const std::string& text, const std::string& what) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, or out_of_range for a number beyond a double (1e400)
        return Status(ErrorCode::kParseError, what + ": invalid JSON: " + e.what());
    }
    RawSidecar s;
    auto bad = [&](const std::string& m) { return Status(ErrorCode::kParseError, what + ": " + m); };
    try {
        if (!j.is_object()) return bad("expected a JSON object");
        if (!j.contains("dims") || !j["dims"].is_array() || j["dims"].size() != 3)
            return bad("field \"dims\" must be an array [w, h, d]");
        for (int i = 0; i < 3; ++i) {
            const auto& v = j["dims"][i];
            if (!v.is_number_unsigned() || v.get<uint64_t>() == 0 || v.get<uint64_t>() > 0xFFFFFFFFull)
                return bad("field \"dims\"[" + std::to_string(i) + "] must be an integer in [1, 2^32)");
        }
        s.desc.dims = {j["dims"][0].get<uint32_t>(), j["dims"][1].get<uint32_t>(), j["dims"][2].get<uint32_t>()};
        if (!j.contains("type") || !j["type"].is_string()) return bad("field \"type\" must be \"u8\", \"u16\" or \"u32\"");
        auto type = parseAttrType(j["type"].get<std::string>());
        if (!type) return type.status().withContext(what + ": ");
        s.desc.type = *type;
        if (j.contains("nodata") && !j["nodata"].is_null()) {
            if (!j["nodata"].is_number_unsigned() || j["nodata"].get<uint64_t>() > attrMaxValue(s.desc.type))
                return bad("field \"nodata\" must be null or a value of the attribute type");
            s.desc.nodata = j["nodata"].get<uint32_t>();
        }
        if (j.contains("voxel_size")) {
            const auto& vs = j["voxel_size"];
            if (!vs.is_array() || vs.size() != 3) return bad("field \"voxel_size\" must be [dx, dy, dz]");
            for (int i = 0; i < 3; ++i) {
                if (!vs[i].is_number() || vs[i].get<double>() <= 0)
                    return bad("field \"voxel_size\" entries must be positive numbers");
                s.voxelSize[size_t(i)] = vs[i].get<double>();
            }
        }
        if (j.contains("family") && j["family"].is_string()) s.family = j["family"];
        if (j.contains("seed") && j["seed"].is_number_unsigned()) s.seed = j["seed"].get<uint64_t>();
        if (j.contains("generator_version") && j["generator_version"].is_string())
            s.generatorVersion = j["generator_version"];
        if (j.contains("attributes")) {
            if (!j["attributes"].is_array()) return bad("field \"attributes\" must be an array");
            for (const auto& a : j["attributes"]) {
                if (!a.is_object() || !a.contains("value") || !a["value"].is_number_unsigned())
                    return bad("each attribute needs an unsigned \"value\"");
                AttributeInfo info;
                info.value = a["value"].get<uint32_t>();
                info.rgba = defaultAttributeColour(info.value);
                if (a.contains("name") && a["name"].is_string()) info.name = a["name"];
                if (a.contains("color")) {
                    const auto& c = a["color"];
                    if (!c.is_array() || (c.size() != 3 && c.size() != 4))
                        return bad("attribute \"color\" must be [r, g, b] or [r, g, b, a] in 0..255");
                    for (size_t i = 0; i < c.size(); ++i) {
                        if (!c[i].is_number_unsigned() || c[i].get<uint32_t>() > 255)
                            return bad("attribute \"color\" entries must be integers in 0..255");
                        info.rgba[i] = c[i].get<uint8_t>();
                    }
                }
                if (a.contains("properties") && a["properties"].is_object())
                    for (const auto& [k, v] : a["properties"].items())
                        info.properties.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
                s.attributes.set(std::move(info));
            }
        }
    } catch (const json::exception& e) {
        return bad(e.what());
    }
    return s;
}

Expected<RawSidecar> readSidecar(const std::string& path) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "sidecar"));
    std::ifstream f(path, std::ios::binary);
    if (!f) return Status(ErrorCode::kIoError, "cannot open sidecar '" + path + "': " + std::strerror(errno));
    std::stringstream ss;
    ss << f.rdbuf();
    return parseSidecar(ss.str(), "sidecar '" + path + "'");
}

std::string sidecarJson(const RawSidecar& s) {
    json j;
    j["dims"] = {s.desc.dims.w, s.desc.dims.h, s.desc.dims.d};
    j["type"] = std::string(attrTypeName(s.desc.type));
    j["nodata"] = s.desc.nodata ? json(*s.desc.nodata) : json(nullptr);
    j["voxel_size"] = {s.voxelSize[0], s.voxelSize[1], s.voxelSize[2]};
    if (!s.family.empty()) j["family"] = s.family;
    if (s.seed) j["seed"] = *s.seed;
    if (!s.generatorVersion.empty()) j["generator_version"] = s.generatorVersion;
    if (!s.attributes.empty()) {
        json arr = json::array();
        for (const auto& a : s.attributes.entries()) {
            json e{{"value", a.value}, {"name", a.name}, {"color", {a.rgba[0], a.rgba[1], a.rgba[2], a.rgba[3]}}};
            if (!a.properties.empty()) {
                json p = json::object();
                for (const auto& [k, v] : a.properties) p[k] = v;
                e["properties"] = p;
            }
            arr.push_back(e);
        }
        j["attributes"] = arr;
    }
    return j.dump(2) + "\n";
}

Status writeSidecar(const std::string& path, const RawSidecar& s) {
    const std::string text = sidecarJson(s);
    return writeFileAtomic(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

Expected<std::unique_ptr<RawFileSource>> RawFileSource::open(const std::string& path, const VolumeDesc& desc) {
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    QS_ASSIGN_OR_RETURN(const int fd, openRegularFile(path, "raw input"));
    struct stat sb;
    if (::fstat(fd, &sb) != 0) {
        const std::string e = std::strerror(errno);
        ::close(fd);
        return Status(ErrorCode::kIoError, "cannot stat '" + path + "': " + e);
    }
    const uint64_t expected = desc.dims.voxels() * attrBytes(desc.type);
    if (uint64_t(sb.st_size) != expected) {
        ::close(fd);
        return Status(ErrorCode::kInvalidArgument,
                      "'" + path + "' is " + std::to_string(sb.st_size) + " bytes, but " + std::to_string(desc.dims.w) +
                          "x" + std::to_string(desc.dims.h) + "x" + std::to_string(desc.dims.d) + " " +
                          std::string(attrTypeName(desc.type)) + " needs " + std::to_string(expected));
    }
    std::unique_ptr<RawFileSource> s(new RawFileSource());
    s->mPath = path;
    s->mDesc = desc;
    s->mFd = fd;
    return s;
}

RawFileSource::~RawFileSource() {
    if (mFd >= 0) ::close(mFd);
}

Status RawFileSource::read(uint32_t z0, uint32_t nz, void* out) {
    const uint64_t plane = mDesc.dims.columns() * attrBytes(mDesc.type);
    uint64_t off = plane * z0, left = plane * nz;
    auto* p = static_cast<uint8_t*>(out);
    while (left) {
        const ssize_t n = ::pread(mFd, p, size_t(std::min<uint64_t>(left, 1 << 30)), off_t(off));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0)
            return {ErrorCode::kIoError, "reading '" + mPath + "' at offset " + std::to_string(off) + ": " +
                                             (n == 0 ? std::string("unexpected end of file") : std::strerror(errno))};
        p += n, off += uint64_t(n), left -= uint64_t(n);
    }
    return Status::ok();
}

Status writeRaw(const std::string& path, const VolumeView& v) {
    return writeFileAtomic(path, std::span(v.data(), v.byteSize())).withContext("writing '" + path + "': ");
}


Status writeRaw(const std::string& path, SlabSource& source, uint64_t slabBytes, const SlabObserver& observer) {
    const VolumeDesc desc = source.desc();
    QS_RETURN_IF_ERROR(checkDims(desc.dims, desc.type));
    const uint32_t planes = slabPlanesFor(desc, slabBytes);
    const uint64_t planeBytes = desc.dims.columns() * attrBytes(desc.type);
    std::vector<uint8_t> buf;
    try {
        buf.resize(size_t(planeBytes * planes));
    } catch (const std::bad_alloc&) {
        return Status(ErrorCode::kOutOfMemory, "cannot allocate a slab buffer of " + std::to_string(planeBytes * planes) +
                                                   " bytes");
    }
    const std::string context = "writing '" + path + "': ";
    auto created = AtomicFile::create(path);
    if (!created) return created.status().withContext(context);
    AtomicFile file = std::move(created).value();
    for (uint32_t z = 0; z < desc.dims.d; z += planes) {
        const uint32_t nz = std::min(planes, desc.dims.d - z);
        QS_RETURN_IF_ERROR(source.read(z, nz, buf.data()).withContext(context));
        QS_RETURN_IF_ERROR(file.write(std::span(buf.data(), size_t(planeBytes * nz))).withContext(context));
        if (observer) QS_RETURN_IF_ERROR(observer(buf.data(), nz).withContext(context));
    }
    return file.commit().withContext(context);
}

}  // namespace qs::convert
