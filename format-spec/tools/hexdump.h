// Annotated hex dump of a .qs file, as printed at the end of the format specification
// (format-spec/quadstack-format.md §17): every field on its own line with its name and
// value. Columns: offset (8 hex digits), two spaces, up to 16 bytes in a 48-character
// column, two spaces, the annotation. tests/format checks the dump in the spec against
// the committed file byte for byte.
#pragma once

#include <string>

#include "file_model.h"

namespace qs::vectors {

// The dump of a valid file; throws std::runtime_error if it does not load.
std::string annotatedHexDump(const Bytes& file);

}  // namespace qs::vectors
