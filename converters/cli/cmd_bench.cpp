// qs bench: the benchmark suite (bench/, qs::bench) — the paper's Table 1 on the
// synthetic families, every representation in one run; results.csv, results.json,
// report.md, sizes.csv and PNG plots in --out.
#include <sys/wait.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli.h"
#include "progress.h"
#include "world.h"
#include "qs/bench/harness.h"

#ifndef QS_BENCH_PLOT_SCRIPT
#define QS_BENCH_PLOT_SCRIPT ""
#endif
#ifndef QS_BENCH_VTK_SCRIPT
#define QS_BENCH_VTK_SCRIPT ""
#endif

namespace qs::cli {

namespace {

struct BenchArgs {
    bool quick = false, paper = false, sizesOnly = false, noPlots = false;
    std::optional<double> scale;
    std::string renderSize;
    std::vector<std::string> families, reps;
    std::string out, compare, python, plotScript = QS_BENCH_PLOT_SCRIPT;
    uint32_t builds = 5, archivalBuilds = 0, columns = 1 << 14, decodes = 3;
    uint64_t queries = 1 << 20, seed = 1;
    unsigned threads = 0;
    double maxLoad = 0.5;
    bool refuseLoaded = false;
    bool noVtk = false, noImages = false;
    std::string vtkPython, vtkScript = QS_BENCH_VTK_SCRIPT;
    uint32_t vtkFrames = 5;
    bool noZarr = false;
    std::string zarrPython, zarrScript = QS_BENCH_ZARR_SCRIPT;
    ProgressFlag progress;
    bool json = false;
};

// The Python of the plots: --python, $QS_BENCH_PYTHON, else python3.
std::string plotPython(const BenchArgs& a) {
    if (!a.python.empty()) return a.python;
    if (const char* env = std::getenv("QS_BENCH_PYTHON"); env && *env) return env;
    return "python3";
}

// The Python of a peer measured by a script (VTK, Zarr): --NAME-python, else
// $QS_BENCH_<WHAT>_PYTHON, else the plots' Python; nothing (and a note on stderr) when the
// script is missing or that Python cannot import the peer's module.
std::optional<std::string> peerPython(const BenchArgs& a, const std::string& what, const std::string& name,
                                      const std::string& given, const std::string& script,
                                      bool (*available)(const std::string&, std::string&)) {
    std::string py = given, upper = what;
    for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
    if (py.empty())
        if (const char* env = std::getenv(("QS_BENCH_" + upper + "_PYTHON").c_str()); env && *env) py = env;
    if (py.empty()) py = plotPython(a);
    std::string why;
    if (script.empty() || !std::filesystem::exists(script)) {
        std::cerr << "qs bench: " << what << " rows skipped: script '" << script << "' not found (--" << name
                  << "-script)\n";
        return std::nullopt;
    }
    if (!available(py, why)) {
        std::cerr << "qs bench: " << what << " rows skipped: " << why << " (--" << name << "-python PATH, or --no-"
                  << name << ")\n";
        return std::nullopt;
    }
    return py;
}

struct CompareArgs {
    std::string a, b;
    bool json = false, all = false;
    double tolerance = 0;
};

void runCompare(const CompareArgs& a) {
    bench::CompareOptions o;
    o.tolerance = a.tolerance;
    const bench::Comparison c = unwrap(bench::compareRuns(a.a, a.b, o));
    std::cout << (a.json ? bench::comparisonJson(c) : bench::comparisonText(c, a.all));
    if (c.failed())
        throw CliError(kExitFailedCheck, std::to_string(c.sizesChanged) + " sizes changed, " +
                                             std::to_string(c.slower) + " timings slower than their spreads allow");
}

std::vector<std::string> splitCommas(const std::vector<std::string>& in) {
    std::vector<std::string> out;
    for (const std::string& s : in) {
        std::stringstream ss(s);
        for (std::string item; std::getline(ss, item, ',');)
            if (!item.empty()) out.push_back(item);
    }
    return out;
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// Runs the plotting script; returns the PNG files it wrote (names relative to dir).
std::vector<std::string> makePlots(const BenchArgs& a, const std::string& dir) {
    const std::string python = plotPython(a);
    if (a.plotScript.empty() || !std::filesystem::exists(a.plotScript)) {
        std::cerr << "qs bench: plots skipped: plotting script '" << a.plotScript << "' not found (--plot-script)\n";
        return {};
    }
    const std::string cmd = shellQuote(python) + " " + shellQuote(a.plotScript) + " " +
                            shellQuote(dir + "/results.json") + " " + shellQuote(dir);
    std::vector<std::string> pngs;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) {
        std::cerr << "qs bench: plots skipped: cannot run " << python << "\n";
        return {};
    }
    char line[512];
    while (std::fgets(line, sizeof line, p)) {
        std::string s(line);
        while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
        if (!s.empty()) pngs.push_back(s);
    }
    const int status = ::pclose(p);
    if (status != 0) {
        std::cerr << "qs bench: plots skipped: " << python
                  << " failed (it needs matplotlib: ./quadstack.sh bench sets up a virtual environment, or pass "
                     "--python PATH)\n";
        return {};
    }
    return pngs;
}

void run(const BenchArgs& a, std::string* dirOut = nullptr) {
    if (a.quick && a.paper) fail("--quick and --paper exclude each other");
    bench::BenchOptions o;
    o.mode = a.paper ? "paper" : a.scale ? "custom" : "quick";
    o.scale = a.scale ? *a.scale : a.paper ? 1.0 : 0.25;
    if (a.scale && (a.quick || a.paper)) fail("--scale replaces --quick and --paper");
    o.seed = a.seed;
    o.families = splitCommas(a.families);
    o.variants = splitCommas(a.reps);
    o.reps = a.builds;
    o.archivalReps = a.archivalBuilds;
    o.pointQueries = a.queries;
    o.columnQueries = a.columns;
    o.decodeReps = a.decodes;
    o.threads = a.threads;
    if (!a.renderSize.empty()) {
        unsigned w = 0, h = 0;
        char end = 0;
        if (std::sscanf(a.renderSize.c_str(), "%ux%u%c", &w, &h, &end) != 2 || (w == 0) != (h == 0) ||
            w > kMaxImageSide || h > kMaxImageSide)
            fail("--render-size must be WIDTHxHEIGHT (0x0: no rendering), got '" + a.renderSize + "'");
        o.renderWidth = w, o.renderHeight = h;
    }
    o.sizesOnly = a.sizesOnly || !a.compare.empty();
    if (o.reps == 0 || o.pointQueries == 0 || o.columnQueries == 0 || o.decodeReps == 0)
        fail("--builds, --queries, --columns and --decodes must be at least 1");
    // The suite reports steps, not fractions: one line per step on a terminal.
    if (a.progress.enabled()) o.progress = [](const std::string& line) { std::cerr << line << "\n"; };
    if (!(a.maxLoad > 0)) fail("--max-load must be positive");
    o.maxLoadPerCore = a.maxLoad;
    o.refuseLoaded = a.refuseLoaded;

    const std::string dir = a.out.empty() ? "out/bench-" + o.mode : a.out;
    if (dirOut) *dirOut = dir;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) fail("cannot create the output folder '" + dir + "': " + ec.message());
    if (!o.sizesOnly && o.renderWidth && o.renderHeight) {
        if (!a.noImages) o.imageDir = dir + "/images";
        if (!a.noVtk) {
            if (auto py = peerPython(a, "VTK", "vtk", a.vtkPython, a.vtkScript, &bench::vtkAvailable))
                o.vtkPython = *py, o.vtkScript = a.vtkScript, o.vtkFrames = a.vtkFrames, o.vtkWorkDir = dir;
        }
    }

    if (!a.noZarr && a.compare.empty()) {  // --compare checks the committed sizes, which have no Zarr rows
        if (auto py = peerPython(a, "Zarr", "zarr", a.zarrPython, a.zarrScript, &bench::zarrAvailable))
            o.zarrPython = *py, o.zarrScript = a.zarrScript, o.zarrWorkDir = dir;
    }

    const bench::Results r = unwrap(bench::run(o));
    const std::string sizes = bench::sizesCsv(r);
    check(writeFileAtomic(dir + "/sizes.csv", std::span(reinterpret_cast<const uint8_t*>(sizes.data()), sizes.size())));
    std::cout << "wrote " << dir << "/sizes.csv\n";
    int code = 0;
    if (!a.compare.empty()) {
        const std::string diff = unwrap(bench::compareSizes(r, a.compare));
        if (!diff.empty()) {
            std::cout << "sizes differ from " << a.compare << ":\n"
                      << diff << "if the change is intended, update the file:\n  cp " << dir << "/sizes.csv "
                      << a.compare << "\n";
            code = kExitFailedCheck;
        } else {
            std::cout << "sizes match " << a.compare << "\n";
        }
    } else {
        check(bench::writeCsv(r, dir + "/results.csv"));
        check(bench::writeJson(r, dir + "/results.json"));
        const std::vector<std::string> plots = a.noPlots ? std::vector<std::string>{} : makePlots(a, dir);
        const std::string md = bench::reportMarkdown(r, plots);
        check(writeFileAtomic(dir + "/report.md", std::span(reinterpret_cast<const uint8_t*>(md.data()), md.size())));
        std::cout << "wrote " << dir << "/results.csv, results.json, report.md";
        for (const std::string& p : plots) std::cout << ", " << p;
        std::cout << "\n";
    }
    {
        char line[128];
        std::snprintf(line, sizeof line, "%zu datasets x %zu representations in %.1f s\n", r.datasets.size(),
                      r.variants.size(), r.seconds);
        std::cout << line;
    }
    if (!o.sizesOnly) std::cout << bench::loadLine(r) << "\n";
    for (const std::string& f : r.failures) std::cout << "FAILED: " << f << "\n";
    if (!r.failures.empty()) code = kExitFailedCheck;
    if (code)
        throw CliError(code, r.failures.empty() ? "sizes changed" : std::to_string(r.failures.size()) + " failures");
}

}  // namespace

void registerBench(CLI::App& app) {
    auto a = std::make_shared<BenchArgs>();
    CLI::App* cmd = app.add_subcommand(
        "bench",
        "Benchmark suite: every representation on the synthetic families, the paper's Table 1 (bench/README.md)");
    cmd->add_flag("--quick", a->quick, "Datasets at scale 0.25 (the default)");
    cmd->add_flag("--paper", a->paper, "Datasets at scale 1 (the paper's resolutions)");
    cmd->add_option("--scale", a->scale, "Any other dataset scale")->check(CLI::PositiveNumber);
    cmd->add_option("--families", a->families, "Dataset families, comma-separated (default: all; qs gen --list)");
    cmd->add_option("--reps,--representations", a->reps,
                    "Representations, comma-separated (default: all): dense, sbr, octree, gigavoxels, block444, openvdb, zstd, "
                    "xz, quadstack-raw, quadstack, quadstack-e1, quadstack-e2");
    cmd->add_option("--builds", a->builds, "Timed builds per representation (median, min, max)")->capture_default_str();
    cmd->add_option("--archival-builds", a->archivalBuilds,
                    "Timed builds of zstd and xz (default: --builds; they are by far the slowest)");
    cmd->add_option("--queries", a->queries, "Point queries per kind (random, coherent)")->capture_default_str();
    cmd->add_option("--columns", a->columns, "Column queries per representation")->capture_default_str();
    cmd->add_option("--decodes", a->decodes, "Full decodes per representation")->capture_default_str();
    cmd->add_option("--seed", a->seed, "Dataset seed")->capture_default_str();
    cmd->add_option("--render-size", a->renderSize,
                    "Frame size of the rendering rows, WIDTHxHEIGHT (five views, both modes; 0x0: none)")
        ->default_val("320x180");
    cmd->add_option("--out", a->out, "Output folder (default: out/bench-quick, out/bench-paper)");
    cmd->add_flag("--sizes-only", a->sizesOnly,
                  "One build per representation: sizes (and lossy errors) only, no timings");
    cmd->add_option("--compare", a->compare,
                    "Sizes only, compared with a committed sizes file (bench/results/quick-sizes.csv); exit 1 when "
                    "they differ");
    cmd->add_flag("--no-plots", a->noPlots, "Do not draw the PNG plots");
    cmd->add_option("--python", a->python, "Python with matplotlib for the plots (default: $QS_BENCH_PYTHON, python3)");
    cmd->add_option("--plot-script", a->plotScript, "The plotting script")->capture_default_str();
    cmd->add_flag("--no-vtk", a->noVtk, "No VTK rows (VTK's GPU volume ray caster on the dense grid)");
    cmd->add_option("--vtk-python", a->vtkPython,
                    "Python with the vtk wheel for the VTK rows (default: $QS_BENCH_VTK_PYTHON, else the plots' "
                    "Python when it imports vtk)");
    cmd->add_option("--vtk-script", a->vtkScript, "The VTK rendering script")->capture_default_str();
    cmd->add_flag("--no-zarr", a->noZarr, "No Zarr rows (Zarr v3, Blosc zstd 64^3 chunks, through Python)");
    cmd->add_option("--zarr-python", a->zarrPython,
                    "Python with the zarr package for the Zarr rows (default: $QS_BENCH_ZARR_PYTHON, else the plots' "
                    "Python when it imports zarr)");
    cmd->add_option("--zarr-script", a->zarrScript, "The Zarr script")->capture_default_str();
    cmd->add_option("--vtk-frames", a->vtkFrames, "Timed VTK frames per view (after two untimed)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--no-images", a->noImages,
                  "Do not save the ray casters' images (default: OUT/images/DATASET/VARIANT_MODE_viewN.png)");
    cmd->add_option("--max-load", a->maxLoad,
                    "Load guard: CPU used by other processes, in cores per core, above which the machine counts as "
                    "loaded (every timing marked loaded); this run's own threads do not count")
        ->capture_default_str();
    cmd->add_flag("--refuse-loaded", a->refuseLoaded,
                  "Do not time on a loaded machine: exit 2 at the start, or where the load rises during the run");
    addThreads(cmd, a->threads);
    addProgressFlags(cmd, a->progress);

    auto c = std::make_shared<CompareArgs>();
    CLI::App* cmp = cmd->add_subcommand(
        "compare", "Ratios of two runs (B / A, from their results.json): sizes must match exactly, timings are "
                   "compared with their spreads; exit 1 when a size changed or a median got slower");
    cmp->add_option("A", c->a, "Folder of the first run (--out of qs bench)")->required();
    cmp->add_option("B", c->b, "Folder of the second run")->required();
    cmp->add_flag("--json", c->json, "Print the comparison as JSON");
    cmp->add_flag("--all", c->all, "List every timing, not only those outside their spreads");
    cmp->add_option("--tolerance", c->tolerance,
                    "Extra relative slack: slower only when B's median exceeds A's max x (1 + T)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmp->callback([c] { runCompare(*c); });
    cmd->add_flag("--json", a->json,
                  "Print JSON: {out, results (results.json of the run; null with --compare), log, exit} instead of "
                  "the text (the files are written as without it)");
    cmd->callback([a, cmp] {
        if (cmp->parsed()) return;
        if (!a->json) return run(*a);
        std::string dir;
        int code = 0;
        std::string error;
        const std::string log = captureStdout([&] {
            try {
                run(*a, &dir);
            } catch (const CliError& e) {  // reported in the JSON, then again as the exit
                code = e.code();
                error = e.what();
            }
        });
        nlohmann::json j = {{"out", dir}, {"exit", code}, {"results", nullptr}, {"log", nlohmann::json::array()}};
        std::istringstream ls(log);
        for (std::string line; std::getline(ls, line);)
            if (!line.empty()) j["log"].push_back(line);
        if (a->compare.empty() && !dir.empty()) {
            std::ifstream f(dir + "/results.json");
            if (f) j["results"] = nlohmann::json::parse(f, nullptr, false);
        }
        std::cout << j.dump(2) << "\n";
        if (code) throw CliError(code, error);
    });
}

}  // namespace qs::cli
