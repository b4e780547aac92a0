// qs convert — the converters' formats: .vdb in and out, and the baseline files of --to.
#pragma once

#include <string>

#include "cli.h"

namespace qs::cli {

struct FormatOptions {
    VdbOptions vdb;  // --grid, --quantize, --inactive
    std::string to;  // --to NAME: write a baseline representation file
};

// openVolume() for the converters' formats: a .vdb file (by extension) or a file whose
// first bytes are a representation's magic (a baseline file of `qs convert --to`, or a
// .qs file under another name). Fills `in` and returns true, or returns false.
bool openOtherFormat(const std::string& path, const RawInputOptions& raw, const VdbOptions& vdb, VolumeInput& in);

// Adds --to and the VDB options to a command.
void addFormatOptions(CLI::App* cmd, FormatOptions& options);

// Writes `out` when it is a .vdb file or --to names a representation, printing one line
// about what was written (and, with verbose, the sizes); returns false when `out` is
// for the caller (.qs, raw).
bool writeOtherFormat(const std::string& out, VolumeInput& in, const FormatOptions& options, unsigned threads,
                      bool verbose);

}  // namespace qs::cli
