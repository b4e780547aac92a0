// QuadStack benchmark suite — the paper's Table 1 (Graciano et al. 2020, §7.2–7.3) on the
// synthetic families of datasets-gen, every representation of qs/convert/representation.h
// measured in one run on one machine (docs/ARCHITECTURE.md §9: targets are ratios within a run).
//
// For each dataset (family at a scale, seed 1, u8) and each variant (a representation
// with its options; QuadStack once per codec setting) the harness measures:
//   sizes      bytes in memory and of the file, as bits per voxel and as a ratio to dense
//   build      wall time of Representation::build() over `reps` builds (median, min, max)
//              and the peak resident memory of each build (see below)
//   queries    random and coherent point queries (ns per query, the same points for every
//              variant), column queries (a 1 × 1 × d box decode per column; QuadStack also
//              its run query QuadStack::column()), full decode throughput
//   checks     lossless variants decode bit for bit to the input and every point query
//              answers the decoded value; lossy variants report their voxel error
//              against the input (qs::compareSbr)
//   rendering  variants with a ray caster (Representation::render(): dense, octree,
//              gigavoxels, block444, quadstack) render the five standard views (qs/render.h) in
//              surface and composite mode with the family's transfer function: ms/frame
//              and M rays/s, the median over the views (and the fastest and slowest)
//
// Isolation: every build and every variant's queries run in a child process (fork). A
// child inherits the dataset copy-on-write, so the parent's memory stays out of its
// accounting; a child that crashes costs its variant, not the run; and libraries with a
// global thread pool (OpenVDB's TBB) start fresh in each child, because the parent never
// uses them.
//
// Peak memory of a build: the child releases free heap pages (malloc_trim), reads its
// resident set R0 (/proc/self/statm), resets its high-water mark to R0 (writing 5 to
// /proc/self/clear_refs), builds and exits; the parent reads the child's high-water mark
// H from wait4(). The build's own memory is H − R0; its peak is input + (H − R0), the
// input being the dense volume the child inherited and had resident at R0.
//
// This is library code: it never prints; progress goes to the caller's callback.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "qs/convert/representation.h"
#include "qs/status.h"
#include "qs/volume.h"

namespace qs::bench {

// A representation with fixed options: one row group of the tables.
struct Variant {
    std::string name;            // "octree", "quadstack-e1"
    std::string representation;  // makeRepresentation() name
    convert::RepresentationOptions options;
    bool lossy = false;           // decode() differs from the input by design
    uint32_t maxError = 0;        // lossy height error bound E (voxels)
    std::string description;      // one line for the report
    uint64_t maxQueries = 0;      // at most this many point queries of each kind and an eighth as
                                  // many column queries (0: all), in batches a tenth (points) or an
                                  // eighth (columns) of the usual: for variants that decompress a
                                  // chunk per query (bench/src/measure.cpp)
};

// Every variant, in table order: dense, sbr, octree, gigavoxels, block444, openvdb, zstd (-19), xz
// (-9), quadstack-raw (raw heightfields), quadstack (block codec, automatic choice per
// heightfield), quadstack-e1 and quadstack-e2 (lossy, |h' − h| <= 1 or 2 voxels).
std::vector<Variant> standardVariants();

struct BenchOptions {
    std::string mode = "quick";  // "quick", "paper" or "custom": recorded in the results
    double scale = 0.25;         // dataset scale (qs::gen::GenParams::scale)
    uint64_t seed = 1;           // dataset seed
    std::vector<std::string> families;  // empty: every family (qs::gen::familyNames())
    std::vector<std::string> variants;  // empty: every standard variant
    uint32_t reps = 5;               // timed builds per variant (>= 1; the tables want >= 5)
    uint32_t archivalReps = 0;       // timed builds of zstd and xz (0: reps): their times are the
                                     // slowest by far and not what the suite compares
    uint64_t pointQueries = 1 << 20;  // per kind (random, coherent)
    uint32_t columnQueries = 1 << 14;  // random columns per variant
    uint32_t decodeReps = 3;          // full decodes per variant (median)
    uint32_t threads = 0;             // build, full-decode and render threads (0: all cores)
    uint32_t renderWidth = 320, renderHeight = 180;  // frame size of the rendering rows (0: no rendering)
    bool sizesOnly = false;           // one build per variant, sizes and errors only
    // Load guard: a run is "loaded" when other work on the machine takes more than
    // maxLoadPerCore × cores: at the start (over a 2-second window) or between two steps
    // of the run (sampled in the parent before every variant and at the end). "Other
    // work" is the machine's busy CPU time (/proc/stat, steal included) minus this
    // process's and its children's (getrusage), in cores, so the run's own threads do
    // not count; the 1-minute load average, which does count them, is recorded beside it.
    // Every timing of a loaded run is marked "loaded" in the CSV, the JSON and the report.
    // With refuseLoaded the run does not time at all then: run() fails at the start, or
    // stops at the step where the load rose.
    double maxLoadPerCore = 0.5;
    bool refuseLoaded = false;
    // VTK's GPU volume ray caster (bench/vtk/render_vtk.py) on the dense grid, rows of
    // representation "vtk": run when vtkPython is set (a Python that imports vtk) and the
    // rendering rows are measured. vtkFrames timed frames per view after two untimed ones.
    std::string vtkPython, vtkScript, vtkWorkDir;
    uint32_t vtkFrames = 5;
    // Zarr v3 (bench/zarr/zarr_rows.py) as a storage peer, rows and variant "zarr": run
    // when zarrPython is set (a Python that imports zarr).
    std::string zarrPython, zarrScript, zarrWorkDir;
    // Where the ray casters' images of the five views go, as PNG (<dir>/<dataset>/
    // <variant>_<mode>_view<i>.png, VTK's beside them); "" for none.
    std::string imageDir;
    // Called with one line per step (no trailing newline), from the parent and from
    // the children (the children's lines are about their own step).
    std::function<void(const std::string&)> progress;
};

// One measured value: a row of results.csv.
struct Row {
    std::string dataset;         // family name
    std::string representation;  // variant name ("" for per-dataset rows such as "voxels")
    std::string metric;          // e.g. "build_s", "file_bpv", "point_random_ns"
    double value = 0;            // the median where several samples were taken
    std::string unit;            // "s", "bytes", "bpv", "ns", "Mvoxel/s", ...
    uint32_t samples = 1;        // samples behind `value`
    std::optional<double> min, max;  // over the samples, where there are several
};

// The machine and build that produced the numbers.
struct MachineInfo {
    std::string cpu;        // /proc/cpuinfo model name
    unsigned cores = 0;     // hardware threads online
    uint64_t memoryBytes = 0;
    std::string compiler;   // compiler id and version
    std::string buildType, buildFlags;
    std::string libraries;  // "zstd 1.5.4, liblzma 5.4.1, OpenVDB 10.0.1, ..."
    std::string gitCommit;  // commit of the source tree (+ "-dirty" when modified)
    std::string date;       // ISO 8601, UTC, when the run started
    std::string loadAverage;  // /proc/loadavg at the start (other work on the machine)
    std::string os;         // uname
    std::string line() const;  // one-line summary for reports
};

// Collects what can be known about this machine and build (never fails; unknown fields
// are "unknown").
MachineInfo machineInfo();

// Per-dataset facts for the tables' head rows.
struct DatasetInfo {
    std::string name;
    Dims dims;
    uint64_t voxels = 0;
    uint32_t maxRuns = 0;        // the paper's "Max Layers": most runs in a column
    double meanRuns = 0;
    uint64_t distinctSequences = 0;
    double seconds = 0;          // wall time spent on the dataset
};

// What the load guard saw (BenchOptions::maxLoadPerCore).
struct LoadRecord {
    double limit = 0;          // maxLoadPerCore × cores
    double atStart = 0;        // other work at the start, in cores (2-second window)
    double max = 0;            // the most other work over one interval between samples, in cores
    double averageAtStart = 0;  // 1-minute load average at the start (this run included)
    double averageMax = 0;      // the highest 1-minute load average sampled (this run included)
    uint32_t samples = 0;
    bool loaded = false;       // some sample exceeded the limit
    std::string firstExceeded;  // the step at which the limit was first exceeded ("" if never)
};

// The 1-minute load average (/proc/loadavg); negative when it cannot be read.
double loadAverage1();

// CPU time spent so far, for the load guard: by the whole machine (the busy fields of the
// "cpu" line of /proc/stat: user, nice, system, irq, softirq, steal) and by this process
// with its waited-for children (getrusage). machine < 0 when /proc/stat cannot be read.
struct CpuTimes {
    double wall = 0;     // steady clock, seconds
    double machine = -1; // CPU-seconds, all cores
    double own = 0;      // CPU-seconds of this process and its children
};
CpuTimes cpuTimes();
// The CPU used by other processes between a and b, in cores (≥ 0); negative when it
// cannot be told (no /proc/stat, or b not after a).
double otherCores(const CpuTimes& a, const CpuTimes& b);

// Whether a row is a timing (its unit is s, ms, us, ns, Mvoxel/s or Mrays/s): the rows a
// loaded run marks and `qs bench compare` compares by spread.
bool isTimingUnit(const std::string& unit);

struct Results {
    BenchOptions options;
    LoadRecord load;
    MachineInfo machine;
    std::vector<Variant> variants;
    std::vector<DatasetInfo> datasets;
    std::vector<Row> rows;
    std::vector<std::string> failures;  // "dataset/variant: message"; the run goes on
    std::string vtkInfo;                // VTK version, window class and OpenGL renderer ("" without VTK)
    std::string zarrInfo;               // zarr version and settings ("" without Zarr)
    double seconds = 0;                 // wall time of the whole run

    // The row (dataset, representation, metric), if measured.
    const Row* find(const std::string& dataset, const std::string& representation, const std::string& metric) const;
};

// Runs the suite. Fails only on bad options (unknown family or variant, reps == 0) or
// when a dataset cannot be generated; a variant that fails is listed in failures and
// the run goes on.
Expected<Results> run(const BenchOptions& options);

// --- Output (bench/src/output.cpp, report.cpp) ---------------------------------------

// results.csv (a row per dataset × representation × metric after a header; the machine
// as leading '#' lines) and results.json (options, machine, variants, datasets, rows,
// failures). Written atomically.
Status writeCsv(const Results& r, const std::string& path);
Status writeJson(const Results& r, const std::string& path);

// The deterministic part: dataset, dims, representation, memory and file bytes, and
// for lossy variants the changed voxels and the largest voxel error. Sorted as run.
std::string sizesCsv(const Results& r);

// Compares sizesCsv(r) with a committed sizes file: "" when equal, else a description of
// every difference (rows changed, missing, added). kIoError when the file cannot be read.
Expected<std::string> compareSizes(const Results& r, const std::string& committedPath);

// Whether `python` can import vtk (the VTK rows); else `why` says why not.
bool vtkAvailable(const std::string& python, std::string& why);
// Whether `python` can import zarr (the Zarr rows); else `why` says why not.
bool zarrAvailable(const std::string& python, std::string& why);

// One line on what the load guard saw (for the CSV header, the report and the CLI).
std::string loadLine(const Results& r);

// report.md: the paper's Table 1 layout (datasets as columns), the §9 targets as ratios,
// QuadStack's Table 2 breakdown, the lossy settings and the machine line. `plots` lists
// the PNG files (relative to the report) to link.
std::string reportMarkdown(const Results& r, const std::vector<std::string>& plots);

// The paper's Tables 1 and 2 as transcribed in bench/paper/table1.csv and table2.csv
// (compiled in), and the report's sections that put this run's rows beside them: every
// figure with its ratio to its own reference row (voxel grid, SBR, VTK), for the family
// and its -paper look-alike ("" when the run has no dataset of the paper).
const char* paperTable1Csv();
const char* paperTable2Csv();
std::string paperComparisonMarkdown(const Results& r);

// --- Comparing two runs (bench/src/compare.cpp, `qs bench compare A/ B/`) ---------------

// One metric present in both runs.
struct ComparedRow {
    std::string dataset, representation, metric, unit;
    double a = 0, b = 0;                 // values (medians) of run A and run B
    std::optional<double> aMin, aMax, bMin, bMax;
    double ratio = 0;                    // b / a (0 when a is 0)
    bool size = false;                   // a deterministic size (bytes, voxel counts, errors)
    bool changed = false;                // size: b != a
    bool slower = false;                 // timing, lower is better: b's median above a's max
                                         // and b's min above a's median (spreads apart)
    bool faster = false;                 // the mirror image
};

struct CompareOptions {
    // Extra relative slack before a median counts as slower: b.median > a.max × (1 + tolerance).
    double tolerance = 0;
};

struct Comparison {
    std::string a, b;                    // the folders
    bool aLoaded = false, bLoaded = false;
    std::vector<ComparedRow> rows;       // in run A's order
    std::vector<std::string> onlyA, onlyB;  // "dataset/representation/metric" present in one run only
    std::vector<std::string> datasetsChanged;  // "dataset: WxHxD -> WxHxD" (generated at other dims)
    uint32_t sizesChanged = 0, slower = 0, faster = 0, sizesCompared = 0, timingsCompared = 0;
    bool failed() const { return sizesChanged > 0 || slower > 0; }
};

// Reads A/results.json and B/results.json and compares every row they share. Sizes (units
// bytes, voxels, and the lossy error rows) must be equal; a timing of a lower-is-better unit
// (s, ms, us, ns) with min and max over two or more samples in both runs is "slower" when
// B's median exceeds A's max (× 1 + tolerance) and B's min exceeds A's median, i.e. when
// their spreads no longer explain the difference. A dataset generated at other dims in B
// counts as one changed size and its rows are not compared. Fails (kIoError / kCorrupt) when a file is missing or malformed.
Expected<Comparison> compareRuns(const std::string& dirA, const std::string& dirB, const CompareOptions& o = {});
// Text for a terminal and the JSON form (--json).
std::string comparisonText(const Comparison& c, bool all);
std::string comparisonJson(const Comparison& c);

}  // namespace qs::bench
