// Tables of points through GDAL's CSV driver (contract in qs/convert/points.h).
#include "qs/convert/points.h"

#include <gdal.h>
#include <ogr_api.h>
#include <cpl_error.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>

#include "qs/io.h"

namespace qs::convert {

namespace {

std::string trim(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    size_t b = 0;
    while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    return s.substr(b);
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

struct DatasetCloser {
    void operator()(void* ds) const {
        if (ds) GDALClose(ds);
    }
};

// The separator the driver picks (it reads the header line the same way): the first of
// tab, ';' and ',' that the header has outside quotes, ',' when it has none.
char headerSeparator(const std::string& path) {
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    bool quoted = false;
    size_t counts[3] = {0, 0, 0};
    for (char c : line) {
        if (c == '"') quoted = !quoted;
        if (quoted) continue;
        if (c == '\t') ++counts[0];
        if (c == ';') ++counts[1];
        if (c == ',') ++counts[2];
    }
    if (counts[0] && !counts[1] && !counts[2]) return '\t';
    if (counts[1] && !counts[2]) return ';';
    return ',';
}

}  // namespace

Expected<CsvTable> readCsvTable(const std::string& path) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "points file"));
    {
        std::ifstream f(path);
        if (!f) return Status(ErrorCode::kIoError, "cannot read points file '" + path + "': " + std::strerror(errno));
        if (f.peek() == std::ifstream::traits_type::eof())
            return Status(ErrorCode::kParseError, "points file '" + path + "' is empty");
    }
    static const bool registered = [] {
        GDALAllRegister();
        return true;
    }();
    (void)registered;
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
    const char* const drivers[] = {"CSV", nullptr};
    const char* const options[] = {"HEADERS=YES", "AUTODETECT_TYPE=NO", "EMPTY_STRING_AS_NULL=NO", nullptr};
    // "CSV:" lets the driver open the file whatever its extension.
    std::unique_ptr<void, DatasetCloser> ds(
        GDALOpenEx(("CSV:" + path).c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, drivers, options, nullptr));
    const std::string gdalMessage = CPLGetLastErrorMsg();
    CPLPopErrorHandler();
    if (!ds || GDALDatasetGetLayerCount(ds.get()) != 1)
        return Status(ErrorCode::kParseError, "points file '" + path + "' is not a CSV table with a header" +
                                                  (gdalMessage.empty() ? std::string() : ": " + gdalMessage));
    OGRLayerH layer = GDALDatasetGetLayer(ds.get(), 0);
    OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
    CsvTable t;
    t.separator = headerSeparator(path);
    const int n = OGR_FD_GetFieldCount(defn);
    for (int i = 0; i < n; ++i) t.columns.push_back(OGR_Fld_GetNameRef(OGR_FD_GetFieldDefn(defn, i)));
    OGR_L_ResetReading(layer);
    while (OGRFeatureH f = OGR_L_GetNextFeature(layer)) {
        std::vector<std::string> row(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i)
            if (OGR_F_IsFieldSetAndNotNull(f, i)) row[size_t(i)] = OGR_F_GetFieldAsString(f, i);
        // The driver numbers data rows from 1 (the header is line 1 of the file).
        t.lines.push_back(size_t(OGR_F_GetFID(f)) + 1);
        t.rows.push_back(std::move(row));
        OGR_F_Destroy(f);
    }
    return t;
}

int csvColumn(const CsvTable& t, std::initializer_list<const char*> names) {
    for (const char* name : names)
        for (size_t i = 0; i < t.columns.size(); ++i)
            if (lower(trim(t.columns[i])) == name) return int(i);
    return -1;
}

Expected<double> csvNumber(const CsvTable& t, const std::string& path, size_t row, int column) {
    const std::string where = "points file '" + path + "' line " + std::to_string(t.lines[row]);
    if (column < 0 || size_t(column) >= t.rows[row].size())
        return Status(ErrorCode::kParseError, where + ": missing column");
    const std::string& raw = t.rows[row][size_t(column)];
    std::string s = trim(raw);
    if (t.separator != ',' && s.find('.') == std::string::npos) std::replace(s.begin(), s.end(), ',', '.');
    char* end = nullptr;
    errno = 0;
    const double v = s.empty() ? 0.0 : std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
        return Status(ErrorCode::kParseError, where + ": '" + raw + "' in column '" + t.columns[size_t(column)] +
                                                  "' is not a number");
    return v;
}

}  // namespace qs::convert
