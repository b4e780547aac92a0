// VTK XML ImageData (.vti) and PolyData (.vtp) writers: see qs/convert/vtk.h.
#include "qs/convert/vtk.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "qs/atomic_file.h"
#include "qs/crs.h"
#include "qs/detail/parallel.h"
#include "qs/geo.h"

namespace qs::convert {
namespace {

constexpr size_t kBlockBytes = size_t(1) << 20;  // uncompressed bytes per zlib block
constexpr int kOffsetDigits = 20;                // width of an offset written before it is known

std::string xmlEscape(const std::string& s) {
    std::string out;
    for (const char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

std::string numberText(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
}

const char* vtkTypeName(AttrType t) {
    return t == AttrType::kU8 ? "UInt8" : t == AttrType::kU16 ? "UInt16" : "UInt32";
}

// A small array written inline as ASCII (field data).
struct InlineArray {
    std::string name, type;  // type: Int64, Float64, UInt8 or String
    int components = 1;
    std::vector<double> numbers;        // numeric arrays
    std::vector<std::string> strings;   // String arrays
};

void writeInline(std::ostringstream& x, const InlineArray& a, const char* indent) {
    const size_t tuples = a.type == "String" ? a.strings.size() : a.numbers.size() / size_t(a.components);
    x << indent << (a.type == "String" ? "<Array" : "<DataArray") << " type=\"" << a.type << "\" Name=\""
      << xmlEscape(a.name) << "\" NumberOfTuples=\"" << tuples << "\"";
    if (a.components != 1) x << " NumberOfComponents=\"" << a.components << "\"";
    x << " format=\"ascii\">\n" << indent << "  ";
    if (a.type == "String") {
        // VTK's ASCII string arrays: every byte as a number, each string ended by a 0.
        for (const std::string& s : a.strings) {
            for (const char c : s) x << unsigned(static_cast<unsigned char>(c)) << ' ';
            x << "0 ";
        }
    } else {
        for (const double v : a.numbers) x << numberText(v) << ' ';
    }
    x << "\n" << indent << (a.type == "String" ? "</Array>\n" : "</DataArray>\n");
}

void writeFieldData(std::ostringstream& x, const std::vector<InlineArray>& arrays, const char* indent) {
    if (arrays.empty()) return;
    x << indent << "<FieldData>\n";
    const std::string inner = std::string(indent) + "  ";
    for (const InlineArray& a : arrays) writeInline(x, a, inner.c_str());
    x << indent << "</FieldData>\n";
}

void addUnits(std::vector<InlineArray>& fields, const std::string& prefix, const AttributeTable& table) {
    if (table.empty()) return;
    InlineArray values{prefix + "unit_values", "Int64"}, names{prefix + "unit_names", "String"},
        colors{prefix + "unit_colors", "UInt8", 4};
    for (const AttributeInfo& e : table.entries()) {
        values.numbers.push_back(e.value);
        names.strings.push_back(e.name);
        for (const uint8_t c : e.rgba) colors.numbers.push_back(c);
    }
    fields.push_back(std::move(values));
    fields.push_back(std::move(names));
    fields.push_back(std::move(colors));
}

void addCrs(std::vector<InlineArray>& fields, const Georeference* g) {
    if (!g || (!g->epsg && g->wkt.empty())) return;
    std::string wkt = g->wkt;
    uint32_t epsg = g->epsg;
    if (const Expected<CrsExport> e = exportCrs(*g)) {
        if (wkt.empty()) wkt = e->wkt;
        if (!epsg) epsg = e->epsg;
    }
    if (epsg) fields.push_back({"epsg", "Int64", 1, {double(epsg)}, {}});
    if (!wkt.empty()) fields.push_back({"crs_wkt", "String", 1, {}, {wkt}});
}

// The output file: the XML head is written with placeholders for the offsets of the
// appended arrays, the arrays stream after it, and the placeholders are filled at the end.
class AppendedFile {
public:
    static Expected<AppendedFile> create(const std::string& path) {
        QS_ASSIGN_OR_RETURN(AtomicFile f, AtomicFile::create(path, std::filesystem::path(path).extension().string()));
        return AppendedFile(std::move(f));
    }

    // A placeholder for an appended array's offset, to put in the head.
    std::string placeholder() { return std::string(kOffsetDigits, '0'); }

    // Writes the head (with `count` placeholders, in the order of the arrays) and opens
    // the appended data.
    Status begin(const std::string& head, size_t count) {
        size_t at = 0;
        const std::string key = "offset=\"" + placeholder() + "\"";
        for (size_t i = 0; i < count; ++i) {
            at = head.find(key, at);
            if (at == std::string::npos) return Status(ErrorCode::kInvalidArgument, "VTK writer: an offset placeholder is missing");
            mSlots.push_back(at + 8);
            at += key.size();
        }
        const std::string open = head + "  <AppendedData encoding=\"raw\">\n   _";
        QS_RETURN_IF_ERROR(put(open));
        mBase = mPos;
        return Status::ok();
    }

    // Appends one array, zlib-compressed in blocks of kBlockBytes (compressed a batch at
    // a time, in parallel).
    Status appendArray(const void* data, uint64_t bytes, int level, unsigned threads) {
        const auto* raw = static_cast<const uint8_t*>(data);
        mOffsets.push_back(mPos - mBase);
        const uint64_t blocks = (bytes + kBlockBytes - 1) / kBlockBytes;
        const uint64_t headerAt = mPos;
        std::vector<uint64_t> header(3 + blocks, 0);
        header[0] = blocks;
        header[1] = kBlockBytes;
        header[2] = bytes % kBlockBytes;  // the partial last block's size; 0: the last block is full
        QS_RETURN_IF_ERROR(put(header.data(), header.size() * 8));
        constexpr uint64_t kBatch = 64;
        std::vector<std::vector<uint8_t>> packed(size_t(std::min(kBatch, blocks)));
        for (uint64_t block = 0; block < blocks; block += kBatch) {
            const uint64_t n = std::min(kBatch, blocks - block);
            bool ok = true;
            detail::parallelFor(n, threads, [&](uint64_t i) {
                const uint64_t at = (block + i) * kBlockBytes;
                const uLong len = uLong(std::min<uint64_t>(kBlockBytes, bytes - at));
                std::vector<uint8_t>& dst = packed[size_t(i)];
                uLongf out = compressBound(len);
                dst.resize(out);
                if (compress2(dst.data(), &out, raw + at, len, level) != Z_OK) ok = false;
                dst.resize(out);
            });
            if (!ok) return Status(ErrorCode::kOutOfMemory, "zlib could not compress a block of '" + mFile.target() + "'");
            for (uint64_t i = 0; i < n; ++i) {
                header[3 + block + i] = packed[size_t(i)].size();
                QS_RETURN_IF_ERROR(put(packed[size_t(i)].data(), packed[size_t(i)].size()));
            }
        }
        return patch(headerAt, header.data(), header.size() * 8);
    }

    // Closes the appended data, fills the offsets and commits the file.
    Status finish() {
        if (mOffsets.size() != mSlots.size()) return Status(ErrorCode::kInvalidArgument, "VTK writer: fewer arrays than offsets");
        QS_RETURN_IF_ERROR(put("\n  </AppendedData>\n</VTKFile>\n"));
        for (size_t i = 0; i < mSlots.size(); ++i) {
            char text[kOffsetDigits + 1];
            std::snprintf(text, sizeof text, "%0*llu", kOffsetDigits, static_cast<unsigned long long>(mOffsets[i]));
            QS_RETURN_IF_ERROR(patch(mSlots[i], text, kOffsetDigits));
        }
        return mFile.commit();
    }

private:
    explicit AppendedFile(AtomicFile f) : mFile(std::move(f)) {}

    Status put(const std::string& s) { return put(s.data(), s.size()); }
    Status put(const void* p, size_t n) {
        QS_RETURN_IF_ERROR(mFile.write({static_cast<const uint8_t*>(p), n}));
        mPos += n;
        return Status::ok();
    }
    Status patch(uint64_t at, const void* p, size_t n) {
        const auto* b = static_cast<const char*>(p);
        while (n) {
            const ssize_t k = ::pwrite(mFile.fd(), b, n, off_t(at));
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0)
                return Status(ErrorCode::kIoError, "cannot write '" + mFile.target() + "': " + std::strerror(errno));
            b += k;
            at += uint64_t(k);
            n -= size_t(k);
        }
        return Status::ok();
    }

    AtomicFile mFile;
    uint64_t mPos = 0, mBase = 0;
    std::vector<uint64_t> mSlots, mOffsets;
};

const char* kHead =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"LittleEndian\" "
    "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n";

std::string headLine(const char* type) {
    char b[256];
    std::snprintf(b, sizeof b, kHead, type);
    return b;
}

}  // namespace

Status writeVtkImage(const std::string& path, const std::vector<VtkVariable>& variables,
                     const std::optional<Georeference>& georef, const VtkImageOptions& options) {
    if (variables.empty()) return Status(ErrorCode::kInvalidArgument, "no variable to write to '" + path + "'");
    const Dims dims = variables[0].source->desc().dims;
    if (!dims.voxels()) return Status(ErrorCode::kInvalidArgument, "an empty volume cannot be written to '" + path + "'");
    for (const VtkVariable& v : variables)
        if (!(v.source->desc().dims == dims))
            return Status(ErrorCode::kInvalidArgument, "variable '" + v.name + "' is not on the grid of the others");
    if (options.level < 1 || options.level > 9)
        return Status(ErrorCode::kInvalidArgument, "zlib level " + std::to_string(options.level) + " is not in 1..9");

    // Geometry: origin, spacing and direction of the voxel-to-CRS map.
    std::array<double, 3> origin{0, 0, 0}, spacing{1, 1, 1};
    std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (georef) {
        const auto& m = georef->voxelToCrs;
        for (int r = 0; r < 3; ++r) origin[r] = m[r * 4 + 3];
        for (int c = 0; c < 3; ++c) {
            const double len = std::hypot(m[c], m[4 + c], m[8 + c]);
            if (!(len > 0) || !std::isfinite(len))
                return Status(ErrorCode::kInvalidArgument,
                              "the georeference maps voxel axis " + std::to_string(c) + " to a zero length: no ImageData");
            spacing[c] = len;
            for (int r = 0; r < 3; ++r) direction[r * 3 + c] = m[r * 4 + c] / len;
        }
    }

    const bool several = variables.size() > 1;
    std::vector<InlineArray> fields;
    bool ghost = true;  // hidden cells where every variable is nodata
    for (const VtkVariable& v : variables) {
        const std::string name = v.name.empty() ? "values" : v.name;
        const std::string prefix = several ? name + "_" : "";
        const std::optional<uint32_t> nodata = v.source->desc().nodata;
        ghost = ghost && nodata.has_value();
        if (nodata) fields.push_back({prefix + "nodata", "Int64", 1, {double(*nodata)}, {}});
        addUnits(fields, prefix, v.attributes);
        if (v.scaleFactor != 1.0) fields.push_back({name + "_scale_factor", "Float64", 1, {v.scaleFactor}, {}});
        if (v.addOffset != 0.0) fields.push_back({name + "_add_offset", "Float64", 1, {v.addOffset}, {}});
        if (!v.units.empty()) fields.push_back({name + "_units", "String", 1, {}, {v.units}});
    }
    addCrs(fields, georef ? &*georef : nullptr);

    // Pieces: z slabs of about 64 MiB over all arrays, so that a slab of every variable is
    // in memory at once and the ghost array is computed from them.
    uint64_t voxelBytes = ghost ? 1 : 0;
    for (const VtkVariable& v : variables) voxelBytes += attrBytes(v.source->desc().type);
    const uint64_t plane = uint64_t(dims.w) * dims.h;
    const uint32_t planes =
        options.piecePlanes ? std::min(options.piecePlanes, dims.d)
                            : uint32_t(std::clamp<uint64_t>((uint64_t(64) << 20) / std::max<uint64_t>(1, plane * voxelBytes),
                                                            1, dims.d));
    const uint32_t pieces = (dims.d + planes - 1) / planes;

    QS_ASSIGN_OR_RETURN(AppendedFile file, AppendedFile::create(path));
    std::ostringstream x;
    x << headLine("ImageData");
    const std::string extent =
        "0 " + std::to_string(dims.w) + " 0 " + std::to_string(dims.h) + " 0 " + std::to_string(dims.d);
    x << "  <ImageData WholeExtent=\"" << extent << "\" Origin=\"" << numberText(origin[0]) << ' '
      << numberText(origin[1]) << ' ' << numberText(origin[2]) << "\" Spacing=\"" << numberText(spacing[0]) << ' '
      << numberText(spacing[1]) << ' ' << numberText(spacing[2]) << "\" Direction=\"";
    for (int i = 0; i < 9; ++i) x << (i ? " " : "") << numberText(direction[i]);
    x << "\">\n";
    writeFieldData(x, fields, "    ");
    const std::string first = variables[0].name.empty() ? "values" : variables[0].name;
    for (uint32_t p = 0; p < pieces; ++p) {
        const uint32_t z0 = p * planes, z1 = std::min(dims.d, z0 + planes);
        x << "    <Piece Extent=\"0 " << dims.w << " 0 " << dims.h << " " << z0 << " " << z1 << "\">\n"
          << "      <PointData>\n      </PointData>\n"
          << "      <CellData Scalars=\"" << xmlEscape(first) << "\">\n";
        for (const VtkVariable& v : variables)
            x << "        <DataArray type=\"" << vtkTypeName(v.source->desc().type) << "\" Name=\""
              << xmlEscape(v.name.empty() ? "values" : v.name) << "\" format=\"appended\" offset=\""
              << file.placeholder() << "\"/>\n";
        if (ghost)
            x << "        <DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"appended\" offset=\""
              << file.placeholder() << "\"/>\n";
        x << "      </CellData>\n    </Piece>\n";
    }
    x << "  </ImageData>\n";
    const size_t arraysPerPiece = variables.size() + (ghost ? 1 : 0);
    QS_RETURN_IF_ERROR(file.begin(x.str(), size_t(pieces) * arraysPerPiece));

    const uint64_t total = dims.voxels() * variables.size();
    uint64_t done = 0;
    std::vector<std::vector<uint8_t>> slabs(variables.size());
    std::vector<uint8_t> hidden;
    for (uint32_t p = 0; p < pieces; ++p) {
        const uint32_t z0 = p * planes, nz = std::min(dims.d, z0 + planes) - z0;
        const uint64_t cells = plane * nz;
        for (size_t k = 0; k < variables.size(); ++k) {
            slabs[k].resize(size_t(cells * attrBytes(variables[k].source->desc().type)));
            QS_RETURN_IF_ERROR(variables[k].source->read(z0, nz, slabs[k].data())
                                   .withContext("variable '" + variables[k].name + "': "));
        }
        for (size_t k = 0; k < variables.size(); ++k) {
            QS_RETURN_IF_ERROR(file.appendArray(slabs[k].data(), slabs[k].size(), options.level, options.threads));
            done += cells;
            if (options.progress) options.progress(done, total);
        }
        if (ghost) {
            hidden.assign(size_t(cells), 32);  // HIDDENCELL unless a variable has data
            for (size_t k = 0; k < variables.size(); ++k) {
                const VolumeDesc& d = variables[k].source->desc();
                const uint32_t nd = *d.nodata;
                const uint8_t* s = slabs[k].data();
                for (uint64_t i = 0; i < cells; ++i) {
                    uint32_t v = 0;
                    std::memcpy(&v, s + i * attrBytes(d.type), attrBytes(d.type));
                    if (v != nd) hidden[size_t(i)] = 0;
                }
            }
            QS_RETURN_IF_ERROR(file.appendArray(hidden.data(), hidden.size(), options.level, options.threads));
        }
    }
    return file.finish();
}

Status writeVtkPolyData(const std::string& path, const VtkMesh& mesh, const Georeference* georef) {
    for (const auto& t : mesh.triangles)
        for (const uint32_t i : t)
            if (i >= mesh.points.size())
                return Status(ErrorCode::kInvalidArgument, "mesh triangle index " + std::to_string(i) + " of " +
                                                               std::to_string(mesh.points.size()) + " points");
    std::vector<InlineArray> fields;
    if (mesh.value) fields.push_back({"unit_value", "Int64", 1, {double(*mesh.value)}, {}});
    if (!mesh.name.empty()) fields.push_back({"unit_name", "String", 1, {}, {mesh.name}});
    fields.push_back({"unit_color", "UInt8", 4, {double(mesh.rgba[0]), double(mesh.rgba[1]), double(mesh.rgba[2]),
                                            double(mesh.rgba[3])}, {}});
    addCrs(fields, georef);
    const std::string zName = georef && georef->vertical == VerticalAxis::kDown ? "depth" : "elevation";

    std::vector<double> coords, heights;
    coords.reserve(mesh.points.size() * 3);
    for (const auto& p : mesh.points) {
        coords.insert(coords.end(), p.begin(), p.end());
        heights.push_back(p[2]);
    }
    std::vector<int64_t> connectivity, offsets;
    for (const auto& t : mesh.triangles) {
        for (const uint32_t i : t) connectivity.push_back(i);
        offsets.push_back(int64_t(connectivity.size()));
    }

    QS_ASSIGN_OR_RETURN(AppendedFile file, AppendedFile::create(path));
    std::ostringstream x;
    x << headLine("PolyData") << "  <PolyData>\n";
    writeFieldData(x, fields, "    ");
    const std::string slot = file.placeholder();
    x << "    <Piece NumberOfPoints=\"" << mesh.points.size()
      << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << mesh.triangles.size()
      << "\">\n"
      << "      <PointData Scalars=\"" << zName << "\">\n"
      << "        <DataArray type=\"Float64\" Name=\"" << zName << "\" format=\"appended\" offset=\"" << slot
      << "\"/>\n      </PointData>\n"
      << "      <CellData>\n      </CellData>\n"
      << "      <Points>\n        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\""
      << slot << "\"/>\n      </Points>\n"
      << "      <Polys>\n"
      << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\"" << slot << "\"/>\n"
      << "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\"" << slot << "\"/>\n"
      << "      </Polys>\n    </Piece>\n  </PolyData>\n";
    QS_RETURN_IF_ERROR(file.begin(x.str(), 4));
    auto append = [&](const void* data, uint64_t bytes) { return file.appendArray(data, bytes, 6, 0); };
    QS_RETURN_IF_ERROR(append(heights.data(), heights.size() * 8));
    QS_RETURN_IF_ERROR(append(coords.data(), coords.size() * 8));
    QS_RETURN_IF_ERROR(append(connectivity.data(), connectivity.size() * 8));
    QS_RETURN_IF_ERROR(append(offsets.data(), offsets.size() * 8));
    return file.finish();
}

}  // namespace qs::convert
