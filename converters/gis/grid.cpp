// Grid writers: ESRI ASCII grid (by hand: a tiny text format), GeoTIFF (GDAL's GTiff
// driver) and OpenEXR (one FLOAT channel).
#include "qs/convert/grid.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <charconv>
#include <cmath>
#include <cpl_conv.h>
#include <cpl_error.h>
#include <filesystem>
#include <gdal_priv.h>
#include <mutex>
#include <ogr_spatialref.h>
#include <vector>

#include "qs/convert/atomic_file.h"
#include "qs/io.h"

namespace qs::convert {

namespace {

std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

void appendNumber(std::string& out, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

// Grid row for file row r.
uint32_t gridRow(const GridPlacement& p, uint32_t height, uint32_t r) { return p.flipRows ? height - 1 - r : r; }

Status checkNodata(const SurfaceGrid& grid, double nodata) {
    for (double z : grid.z)
        if (z == nodata || float(z) == float(nodata)) {
            std::string msg = "a surface value equals the nodata value ";
            appendNumber(msg, nodata);
            return {ErrorCode::kInvalidArgument, msg + ": choose another nodata value"};
        }
    return Status::ok();
}

// GDAL reports errors through a handler; keep it quiet and turn the last message into a
// Status.
class GdalErrors {
public:
    GdalErrors() {
        static std::once_flag once;
        std::call_once(once, [] { GDALAllRegister(); });
        CPLPushErrorHandler(CPLQuietErrorHandler);
        CPLErrorReset();
    }
    ~GdalErrors() { CPLPopErrorHandler(); }
    GdalErrors(const GdalErrors&) = delete;
    GdalErrors& operator=(const GdalErrors&) = delete;
    Status error(const std::string& what) const {
        const char* msg = CPLGetLastErrorMsg();
        return {ErrorCode::kIoError, what + (msg && *msg ? std::string(": ") + msg : std::string())};
    }
};

// The CRS of a georeference for GDAL: from the EPSG code, else the WKT; empty when none.
Status spatialReference(const Georeference& g, OGRSpatialReference& srs, bool& have) {
    have = false;
    if (g.epsg && srs.importFromEPSG(int(g.epsg)) == OGRERR_NONE) {
        have = true;
        return Status::ok();
    }
    if (!g.wkt.empty()) {
        if (srs.importFromWkt(g.wkt.c_str()) != OGRERR_NONE)
            return {ErrorCode::kParseError, "GDAL cannot read the georeference's WKT"};
        have = true;
        return Status::ok();
    }
    if (g.epsg) return {ErrorCode::kUnsupported, "GDAL does not know EPSG:" + std::to_string(g.epsg)};
    return Status::ok();
}

std::string unitSymbol(const Georeference* g) {
    if (!g) return "";
    if (g->linearUnit == "metre" || g->linearUnit == "meter" || g->linearUnit == "m") return "m";
    return g->linearUnit;
}

}  // namespace

Expected<GridPlacement> gridPlacement(const Georeference* georef, uint32_t height) {
    GridPlacement p;
    std::array<double, 6> gt{0, 1, 0, 0, 0, 1};
    if (georef) {
        QS_ASSIGN_OR_RETURN(gt, columnGeotransform(*georef));
    }
    if (gt[5] > 0) {
        // File row r is grid row h - 1 - r: its top edge is grid row edge j = h - r.
        const double h = double(height);
        gt = {gt[0] + gt[2] * h, gt[1], -gt[2], gt[3] + gt[5] * h, gt[4], -gt[5]};
        p.flipRows = true;
    }
    p.geotransform = gt;
    return p;
}

Status writeAsciiGrid(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                      const GridWriteOptions& options) {
    QS_ASSIGN_OR_RETURN(const GridPlacement p, gridPlacement(georef, grid.height));
    const auto& gt = p.geotransform;
    if (gt[2] != 0 || gt[4] != 0) {
        const double rot = std::atan2(gt[4], gt[1]) * 180.0 / 3.14159265358979323846;
        std::string msg = "an ESRI ASCII grid cannot hold a rotated grid (rotation ";
        appendNumber(msg, rot);
        return {ErrorCode::kUnsupported, msg + " degrees): write a GeoTIFF (.tif), which carries the rotation"};
    }
    QS_RETURN_IF_ERROR(checkNodata(grid, options.nodata));
    // After the placement and without rotation, gt[5] < 0: file rows run north to south.
    // Columns run west to east, so a grid whose X falls with i is written mirrored.
    const bool flipCols = gt[1] < 0;
    const double dx = std::abs(gt[1]), dy = std::abs(gt[5]);
    const double xll = flipCols ? gt[0] + gt[1] * grid.width : gt[0];
    const double yll = gt[3] + gt[5] * grid.height;
    std::string out;
    out.reserve(size_t(grid.z.size()) * 8 + 256);
    auto line = [&](const char* key, double v) {
        out += key;
        appendNumber(out, v);
        out += '\n';
    };
    out += "ncols         " + std::to_string(grid.width) + "\n";
    out += "nrows         " + std::to_string(grid.height) + "\n";
    line("xllcorner     ", xll);
    line("yllcorner     ", yll);
    if (dx == dy) {
        line("cellsize      ", dx);
    } else {
        line("dx            ", dx);
        line("dy            ", dy);
    }
    line("NODATA_value  ", options.nodata);
    for (uint32_t r = 0; r < grid.height; ++r) {
        const uint32_t j = gridRow(p, grid.height, r);
        for (uint32_t c = 0; c < grid.width; ++c) {
            const double z = grid.at(flipCols ? grid.width - 1 - c : c, j);
            if (c) out += ' ';
            appendNumber(out, std::isnan(z) ? options.nodata : z);
        }
        out += '\n';
    }
    const auto* bytes = reinterpret_cast<const uint8_t*>(out.data());
    QS_RETURN_IF_ERROR(writeFileAtomic(path, {bytes, out.size()}).withContext("writing '" + path + "': "));
    if (!georef) return Status::ok();
    return writePrj(path, *georef).status();
}

Expected<std::string> writePrj(const std::string& path, const Georeference& georef) {
    GdalErrors errors;
    OGRSpatialReference srs;
    bool have = false;
    QS_RETURN_IF_ERROR(spatialReference(georef, srs, have));
    if (!have) return std::string();
    char* wkt = nullptr;
    const char* const wktOptions[] = {"FORMAT=WKT1_ESRI", nullptr};
    if (srs.exportToWkt(&wkt, wktOptions) != OGRERR_NONE || !wkt) {
        CPLFree(wkt);
        return errors.error("cannot express the CRS as ESRI WKT for the .prj file");
    }
    const std::string prj = std::string(wkt) + "\n";
    CPLFree(wkt);
    const std::string prjPath = std::filesystem::path(path).replace_extension(".prj").string();
    QS_RETURN_IF_ERROR(writeFileAtomic(prjPath, {reinterpret_cast<const uint8_t*>(prj.data()), prj.size()})
                           .withContext("writing '" + prjPath + "': "));
    return prjPath;
}

Status writeGeoTiff(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                    const GridWriteOptions& options) {
    QS_ASSIGN_OR_RETURN(const GridPlacement p, gridPlacement(georef, grid.height));
    QS_RETURN_IF_ERROR(checkNodata(grid, options.nodata));
    GdalErrors errors;
    OGRSpatialReference srs;
    bool haveCrs = false;
    if (georef) QS_RETURN_IF_ERROR(spatialReference(*georef, srs, haveCrs));
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) return {ErrorCode::kUnsupported, "GDAL has no GTiff driver"};
    QS_ASSIGN_OR_RETURN(AtomicOutput out, AtomicOutput::create(path));
    char** createOptions = nullptr;
    createOptions = CSLSetNameValue(createOptions, "COMPRESS", "DEFLATE");
    createOptions = CSLSetNameValue(createOptions, "PREDICTOR", "3");
    GDALDataset* ds = driver->Create(out.path().c_str(), int(grid.width), int(grid.height), 1, GDT_Float32,
                                     createOptions);
    CSLDestroy(createOptions);
    if (!ds) return errors.error("GDAL cannot create '" + path + "'");
    // GDAL 3.6's GDALClose reports failures (e.g. a full disk) only through the error state.
    auto close = [&]() {
        CPLErrorReset();
        GDALClose(ds);
        ds = nullptr;
        return CPLGetLastErrorType() < CE_Failure;
    };
    std::array<double, 6> gt = p.geotransform;
    bool ok = ds->SetGeoTransform(gt.data()) == CE_None;
    if (ok && haveCrs) ok = ds->SetSpatialRef(&srs) == CE_None;
    GDALRasterBand* band = ds->GetRasterBand(1);
    ok = ok && band->SetNoDataValue(options.nodata) == CE_None;
    if (ok && !options.description.empty()) band->SetDescription(options.description.c_str());
    if (ok && !unitSymbol(georef).empty()) ok = band->SetUnitType(unitSymbol(georef).c_str()) == CE_None;
    std::vector<float> row(grid.width);
    for (uint32_t r = 0; ok && r < grid.height; ++r) {
        const uint32_t j = gridRow(p, grid.height, r);
        for (uint32_t i = 0; i < grid.width; ++i) {
            const double z = grid.at(i, j);
            row[i] = float(std::isnan(z) ? options.nodata : z);
        }
        ok = band->RasterIO(GF_Write, 0, int(r), int(grid.width), 1, row.data(), int(grid.width), 1, GDT_Float32, 0,
                            0) == CE_None;
    }
    if (!ok) {
        const Status s = errors.error("GDAL cannot write '" + path + "'");
        close();
        return s;
    }
    if (!close()) return errors.error("GDAL cannot finish '" + path + "'");
    return out.commit();
}

Status writeExr(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                const GridWriteOptions& options) {
    QS_ASSIGN_OR_RETURN(const GridPlacement p, gridPlacement(georef, grid.height));
    std::vector<float> pixels(size_t(grid.width) * grid.height);
    for (uint32_t r = 0; r < grid.height; ++r) {
        const uint32_t j = gridRow(p, grid.height, r);
        for (uint32_t i = 0; i < grid.width; ++i) pixels[size_t(r) * grid.width + i] = float(grid.at(i, j));
    }
    QS_ASSIGN_OR_RETURN(AtomicOutput out, AtomicOutput::create(path));
    try {
        Imf::Header header(int(grid.width), int(grid.height));
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        header.compression() = Imf::ZIP_COMPRESSION;
        const auto& gt = p.geotransform;
        header.insert("geotransform",
                      Imf::M33dAttribute(Imath::M33d(gt[1], gt[2], gt[0], gt[4], gt[5], gt[3], 0, 0, 1)));
        if (georef && georef->epsg)
            header.insert("crs", Imf::StringAttribute("EPSG:" + std::to_string(georef->epsg)));
        else if (georef && !georef->wkt.empty())
            header.insert("crs", Imf::StringAttribute(georef->wkt));
        if (!options.description.empty()) Imf::addComments(header, options.description);
        Imf::OutputFile file(out.path().c_str(), header);
        Imf::FrameBuffer fb;
        fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data()), sizeof(float),
                                  sizeof(float) * grid.width));
        file.setFrameBuffer(fb);
        file.writePixels(int(grid.height));
    } catch (const std::exception& e) {
        return {ErrorCode::kIoError, "OpenEXR cannot write '" + path + "': " + e.what()};
    }
    return out.commit();
}

Status writeGrid(const std::string& path, const SurfaceGrid& grid, const Georeference* georef,
                 const GridWriteOptions& options) {
    const std::string ext = lowerExtension(path);
    if (ext == ".asc") return writeAsciiGrid(path, grid, georef, options);
    if (ext == ".tif" || ext == ".tiff") return writeGeoTiff(path, grid, georef, options);
    if (ext == ".exr") return writeExr(path, grid, georef, options);
    return {ErrorCode::kInvalidArgument,
            "unsupported grid format '" + ext + "' for '" + path + "' (expected .asc, .tif or .exr)"};
}

}  // namespace qs::convert
