// QuadStack benchmark suite — internals: child processes, timing helpers and the
// measurements a child runs (not installed).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "qs/bench/harness.h"
#include "qs/bench/median.h"
#include "qs/render.h"
#include "qs/sbr.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::bench::detail {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Median of a sample (0 for an empty one).
using qs::bench::median;  // qs/bench/median.h

// What a child sent back and how it ended.
struct ChildResult {
    std::string output;       // everything the child wrote to its result pipe
    bool exitedOk = false;    // exited with status 0
    std::string failure;      // why not ("killed by signal 11", "exit status 3")
    uint64_t maxRssBytes = 0;  // the child's high-water resident set (wait4)
};

// Runs fn in a forked child. fn appends its result text to `out`; a failing Status is
// sent as an "error" line. The parent must be single-threaded when it calls this (it
// is: libqs joins its workers before returning).
ChildResult runInChild(const std::function<Status(std::string& out)>& fn);

// The lines a child sends: "metric \t value \t unit \t samples \t min \t max" (min and
// max empty when absent) and "error \t message".
void appendRow(std::string& out, const std::string& metric, double value, const std::string& unit,
               uint32_t samples = 1, std::optional<double> min = {}, std::optional<double> max = {});
// Parses a child's output into rows of (dataset, representation); error lines go to errors.
void parseRows(const std::string& text, const std::string& dataset, const std::string& representation,
               std::vector<Row>& rows, std::vector<std::string>& errors);

// Memory accounting inside a child (see harness.h): releases free heap pages, reads the
// resident set and resets the high-water mark to it. Returns the resident bytes;
// hwmReset tells whether the kernel accepted the reset.
uint64_t startMemoryAccounting(bool& hwmReset);

// Query points shared by every variant of a dataset.
struct QuerySet {
    std::vector<uint32_t> rx, ry, rz;  // uniformly random voxels
    std::vector<uint32_t> cx, cy, cz;  // coherent: walks of kWalk unit steps along random directions
    std::vector<uint32_t> colX, colY;  // random columns
    TransferFunction tf;               // the dataset's default transfer function (rendering rows)
    std::string dataset;               // its name (image file names)
    static constexpr uint32_t kWalk = 256;
};
QuerySet makeQueries(const Dims& dims, uint64_t points, uint32_t columns, uint64_t seed);

// Timed loop over n items in batches: fn(begin, end) processes items [begin, end). The
// result is per item, from the median batch (and the fastest and slowest batch).
struct BatchTiming {
    double median = 0, min = 0, max = 0;  // ns per item
    uint32_t batches = 0;
};
BatchTiming timeBatches(uint64_t n, uint64_t batch, const std::function<void(uint64_t, uint64_t)>& fn);

// A string as one single-quoted shell word.
std::string shellQuote(const std::string& s);
// Runs a shell command; its stdout and exit status (-1 when it did not exit normally).
std::pair<std::string, int> capture(const std::string& cmd);
// A peer measured by a Python script (VTK's renderer, Zarr): writes `volume` as
// WORKDIR/STEM-input.raw (the temporary folder without a work folder) and `spec`, with
// "raw", "dims" and "type" added, as WORKDIR/STEM-spec.json; runs `envPrefix PYTHON SCRIPT
// SPEC`, removes both files and returns the last line of its output parsed as JSON
// (errors name `what`).
Expected<nlohmann::json> runPythonPeer(const std::string& what, const std::string& envPrefix,
                                       const std::string& python, const std::string& script, const std::string& workDir,
                                       const std::string& stem, const VolumeView& volume, nlohmann::json spec);
// Whether `python` can import `module`; else `why` says why not.
bool pythonImportsImpl(const std::string& python, const std::string& module, std::string& why);

// The measurements of one variant on one dataset, run inside a child. `input` is the
// dataset, `inputSbr` its SBR (for the lossy error), `queries` the shared points.
// Build: one timed build and its memory accounting (the parent adds the child's peak).
Status measureBuild(const Variant& v, const VolumeView& input, std::string& out);
// Sizes (and, for lossy variants, the error): one build.
Status measureSizes(const Variant& v, const VolumeView& input, const Sbr& inputSbr, std::string& out);
// Everything but the timed builds: sizes, load, decode and its check, point and column
// queries, QuadStack's build statistics and Table 2 breakdown, and the rendering rows.
Status measureQueries(const Variant& v, const VolumeView& input, const Sbr& inputSbr, const QuerySet& queries,
                      const BenchOptions& options, std::string& out);

// Zarr v3 (bench/src/zarr.cpp, bench/zarr/zarr_rows.py through o.zarrPython): the rows of
// representation "zarr" for one dataset (sizes; with timings unless o.sizesOnly); `info`
// names the zarr version.
Status measureZarr(const BenchOptions& o, const std::string& dataset, const VolumeView& volume, const QuerySet& q,
                   std::vector<Row>& rows, std::string& info);

// VTK's ray caster (bench/src/vtk.cpp): the rendering rows of representation "vtk" for one dataset; `info` names VTK's version,
// window class and OpenGL renderer.
Status renderVtk(const BenchOptions& o, const std::string& dataset, const VolumeView& volume,
                 const TransferFunction& tf, std::vector<Row>& rows, std::string& info);

}  // namespace qs::bench::detail
