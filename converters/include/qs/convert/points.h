// QuadStack converters — tables of points (CSV) through GDAL's CSV driver: quoted cells,
// a header line, and ',', ';' or tab between cells (the driver tells them from the
// header line).
#pragma once

#include <string>
#include <vector>

#include "qs/status.h"

namespace qs::convert {

struct CsvTable {
    std::vector<std::string> columns;            // the header's names, as written
    std::vector<std::vector<std::string>> rows;  // the cells of each data row, as text (quotes removed)
    std::vector<size_t> lines;                   // the line of each row in the file (1: the header)
    char separator = ',';                        // ',', ';' or '\t'
};

// kIoError when the file cannot be read, kParseError when it is not a table with a header.
Expected<CsvTable> readCsvTable(const std::string& path);

// The column named one of `names` (case-insensitive, surrounding blanks ignored); -1 if none.
int csvColumn(const CsvTable& t, std::initializer_list<const char*> names);

// A cell as a number: blanks around it ignored; a decimal comma accepted when the
// separator is not ','. kParseError naming the file, line and cell otherwise.
Expected<double> csvNumber(const CsvTable& t, const std::string& path, size_t row, int column);

}  // namespace qs::convert
