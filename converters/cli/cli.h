// qs command-line tool — shared helpers of the subcommands.
//
// Every subcommand lives in its own cmd_*.cpp and registers itself on the CLI11 app
// (main.cpp lists them). A failing command throws CliError, which main turns into one
// line on stderr and the exit code (2: bad input or usage; 1: a check that failed).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "qs/convert/raw.h"
#include "qs/convert/vdb.h"
#include "qs/qs.h"

namespace qs::cli {

inline constexpr int kExitFailedCheck = 1;
inline constexpr int kExitBadInput = 2;

class CliError : public std::runtime_error {
public:
    CliError(int code, const std::string& msg) : std::runtime_error(msg), mCode(code) {}
    int code() const { return mCode; }

private:
    int mCode;
};

[[noreturn]] inline void fail(const std::string& message, int code = kExitBadInput) { throw CliError(code, message); }
[[noreturn]] inline void fail(const Status& s, int code = kExitBadInput) { throw CliError(code, s.message()); }
inline void check(const Status& s) {
    if (!s) fail(s);
}
template <typename T>
T unwrap(Expected<T> e) {
    if (!e) fail(e.status());
    return std::move(e).value();
}

// Options that describe a raw input when there is no sidecar.
struct RawInputOptions {
    std::vector<uint32_t> dims;  // W H D
    std::string type;            // u8|u16|u32
    std::optional<uint32_t> nodata;
    // --var: the variables to read, of a NetCDF input or of a .qs file of several
    // variables (NAME[,NAME...], repeatable; empty: all of them).
    std::vector<std::string> variables;
    // NetCDF inputs: scalar variables stored quantised, by name: the tolerance (qs convert
    // --attr-tolerance NAME=T; convert::NetcdfImportOptions::tolerance).
    std::map<std::string, double> tolerances;
    uint64_t netcdfMaxVoxelsPerByte = 0;  // NetCDF inputs: --max-voxels-per-byte (0: the default)
    void add(CLI::App* cmd);
};

// Options that pick and map the grid of a .vdb input (--grid also names the grid of a
// .vdb output). See qs/convert/vdb.h for the mappings.
struct VdbOptions {
    std::string grid;                  // --grid NAME
    std::string quantize;              // --quantize LO:HI | auto
    std::optional<uint32_t> inactive;  // --inactive VALUE
    void add(CLI::App* cmd);
    // The reader's options; the attribute type of a quantized grid is --type.
    convert::VdbReadOptions readOptions(const RawInputOptions& raw) const;
};

// An input volume of any supported kind, as a slab source plus what came with it.
struct VolumeInput {
    std::unique_ptr<SlabSource> source;
    std::optional<convert::RawSidecar> sidecar;  // raw inputs (dims, type, voxel size of others)
    std::shared_ptr<const QuadStack> quadstack;  // .qs inputs
    std::optional<convert::VdbVolumeInfo> vdb;   // .vdb inputs
    std::string format;                          // "raw", "qs", "vdb", "netcdf" or a baseline's name
    std::optional<Georeference> georef;          // inputs that carry one (.nc)
    std::string layoutJson;                      // how the input lays out its data (.nc), kept in the metadata
    // Inputs of several variables on one grid (.nc, and .qs files with VARS): this input is
    // the first variable, `more` the others, each with its name (units, scale and offset
    // as the file gives them). A single-variable input has `more` empty and may have no name.
    std::string name, units;
    double scaleFactor = 1.0, addOffset = 0.0;
    std::vector<VolumeInput> more;
    std::shared_ptr<const Dataset> dataset;      // .qs inputs: every variable of the file
};

// The variables of an input in order: the input itself, then `more`.
std::vector<const VolumeInput*> variablesOf(const VolumeInput& in);
// The georeference an output of the input carries: the .qs file's, else the input's own.
std::optional<Georeference> outputGeoref(const VolumeInput& in);

// Lower-case extension of a path including the dot ("" when none).
std::string extensionOf(const std::string& path);

// Opens IN for reading as a volume: .qs (decoded on the fly), .vdb (one grid, see
// VdbOptions), a baseline file written by `qs convert --to` (recognised by its magic
// bytes), else raw (+ sidecar or the raw options).
VolumeInput openVolume(const std::string& path, const RawInputOptions& raw, const VdbOptions& vdb = {});

// Opens a .qs file (mapped; checksums verified). In a file of several variables,
// `variable` names the one to return (empty: variable 0, with a note on stderr naming the
// others; an unknown name: exit 2 with the names there are).
QuadStack openQuadStack(const std::string& path, bool verify = true, const std::string& variable = "");
// Adds --var NAME to a command that works on one variable (default: variable 0).
void addVariableOption(CLI::App* cmd, std::string& variable);

// Every variable of a .qs file, or those of `names` in that order (empty: all). exit 2 for
// an unknown name.
struct OpenedVariables {
    Dataset dataset;
    std::vector<size_t> picked;  // indices into dataset.variables
    bool several() const { return dataset.variables.size() > 1; }
};
OpenedVariables openVariables(const std::string& path, const std::vector<std::string>& names);
// Bytes of the sections of variable `tree` (its TREE..PALT, MIPS and ATTR) in a file of
// several variables; with no VARS, of the file's one tree.
uint64_t variableBytes(const FileInfo& info, uint32_t tree);
// TREE, GSTK, HDIR, HDAT, PALT, MIPS, ATTR: the sections each variable has its own of.
bool isTreeSection(uint32_t id);

// Adds --var NAME[,NAME...] (repeatable) to a command that reports several variables.
void addVariablesOption(CLI::App* cmd, std::vector<std::string>& names);

// Adds subcommand `name` of a .qs file (or a volume): its first positional argument FILE,
// required, into `file` (described by fileHelp). Returns the subcommand.
CLI::App* addFileCommand(CLI::App& app, const std::string& name, const std::string& description, std::string& file,
                         const std::string& fileHelp);

// Adds --threads to a command.
void addThreads(CLI::App* cmd, unsigned& threads);

// Formats bytes as "1.23 MB".
std::string humanBytes(uint64_t bytes);

}  // namespace qs::cli
