// QuadStack — several variables on one grid: qs::Dataset and its .qs files.
//
// A dataset is what a NetCDF file of a voxel model holds: one grid (dimensions,
// georeference, metadata) and several variables on it, such as a stratigraphic unit code
// and a lithoclass. Each variable is its own QuadStack (its own tree, palette, attribute
// type, nodata and attribute table); they share the dimensions, the georeference and the
// metadata. On disk (format 1.1, feature Variables, format-spec §15.2) variable k's tree
// sections carry Tree_Index k, and a VARS section names the variables:
//
//   | header | directory | TREE..PALT (0) | FEAT | VARS | TREE..PALT (1) | ... | MIPS/ATTR (k) | GEOR | META |
//
// A dataset of one variable is written as the plain single-variable file (format 1.0 when
// it uses no other 1.1 feature), byte for byte what qs::writeFile(QuadStack) writes; its
// variable's name and units are then not stored.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "qs/io.h"
#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs {

// One variable: what VARS says of it, and its data.
struct Variable {
    std::string name;   // 1..255 bytes of UTF-8, unique in the dataset ("" only in a one-variable dataset)
    std::string units;  // e.g. "1" or "" (at most 255 bytes)
    // A stored code v stands for v × scaleFactor + addOffset (CF scale_factor / add_offset,
    // used for quantised floats); 1 and 0 when the codes are the values.
    double scaleFactor = 1.0;
    double addOffset = 0.0;
    // The variable's voxels: its type, nodata and attribute table are its own. Its
    // georeference and metadata are ignored on write (the dataset's are written) and set
    // to the dataset's on read.
    QuadStack data;
};

struct Dataset {
    std::vector<Variable> variables;
    std::optional<Georeference> georef;  // shared by every variable
    std::string metadata;                // shared JSON metadata (META)

    // The variable of that name, or nullptr.
    const Variable* find(std::string_view name) const;
    // The index of the variable of that name; kNotFound naming the variables there are.
    Expected<size_t> indexOf(std::string_view name) const;
    // The names, comma-separated (for messages).
    std::string names() const;
};

// What writeFile(Dataset) refuses before it writes a byte: no variable; more than 256;
// dimensions that differ from variable 0's (the message names the variable); a name that
// is empty (with two or more variables), longer than 255 bytes or used twice; a scale
// factor that is zero or not finite; and each variable's checkWritable. kInvalidArgument.
Status checkDataset(const Dataset& ds);

// The bytes of the file: one variable, the single-variable file; several, format 1.1 with
// VARS (Tree_Index k for variable k) and the union of the variables' features.
Expected<std::vector<uint8_t>> serialize(const Dataset& ds, const WriteOptions& options = {});
// Atomic, as writeFile(QuadStack).
Status writeFile(const Dataset& ds, const std::string& path, const WriteOptions& options = {});

// Reads every variable of a file, with the load checks of every tree (and full validation
// of every tree under options.checkInvariant). A file without VARS gives one variable
// without a name. options.variable is ignored. `info` as readFile's.
Expected<Dataset> readDataset(const std::string& path, const ReadOptions& options = {}, FileInfo* info = nullptr);
Expected<Dataset> readDatasetMemory(std::span<const uint8_t> bytes, const ReadOptions& options = {},
                                    FileInfo* info = nullptr, std::shared_ptr<const void> keepAlive = {});

// Full validation (format-spec §11.3) of every variable in order: the invariant at every
// column, then the MIPS texels; the first error names the variable.
Status validateDataset(const Dataset& ds, unsigned threads = 0,
                       uint64_t maxWorkPerByte = kDefaultValidationWorkPerByte);

}  // namespace qs
