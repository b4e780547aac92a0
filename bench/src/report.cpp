// QuadStack benchmark suite — report.md: the paper's Table 1 (datasets as columns, one
// section per measure, the best of each dataset column in bold), the docs/ARCHITECTURE.md §9 targets
// as ratios measured in the same run, QuadStack's Table 2 breakdown and the lossy
// settings.
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <sstream>

#include "qs/bench/harness.h"

namespace qs::bench {

namespace {

constexpr double kMB = 1e6;  // the paper's MB

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string seconds(double s) { return s < 0.01 ? fmt("%.4f", s) : s < 10 ? fmt("%.3f", s) : fmt("%.1f", s); }
std::string megabytes(double bytes) {
    const double mb = bytes / kMB;
    return mb < 0.1 ? fmt("%.3f", mb) : mb < 10 ? fmt("%.2f", mb) : fmt("%.1f", mb);
}
std::string general(double v) { return v < 10 ? fmt("%.2f", v) : v < 1000 ? fmt("%.1f", v) : fmt("%.0f", v); }

const Variant* findVariant(const Results& r, const std::string& name) {
    for (const Variant& v : r.variants)
        if (v.name == name) return &v;
    return nullptr;
}

bool randomAccess(const Variant& v) { return v.representation != "zstd" && v.representation != "xz"; }

// One section of Table 1: a row per variant, a cell per dataset. value() gives the
// number a cell is ranked by (none: "—" or n/a); text() formats it. The best candidate of
// each column (lowest, or highest with higherIsBetter) is bold.
struct Section {
    std::string title;
    std::function<std::optional<double>(const std::string& ds, const Variant& v)> value;
    std::function<std::string(const std::string& ds, const Variant& v, double value)> text;
    std::function<bool(const Variant& v)> candidate;
    bool higherIsBetter = false;
};

void writeSection(std::ostringstream& os, const Results& r, const Section& s) {
    os << "| **" << s.title << "** |";
    for (size_t i = 0; i < r.datasets.size(); ++i) os << " |";
    os << "\n";
    std::vector<const Variant*> best(r.datasets.size(), nullptr);
    std::vector<double> bestValue(r.datasets.size(), 0);
    for (size_t i = 0; i < r.datasets.size(); ++i)
        for (const Variant& v : r.variants) {
            if (!s.candidate(v)) continue;
            const auto x = s.value(r.datasets[i].name, v);
            if (!x) continue;
            if (!best[i] || (s.higherIsBetter ? *x > bestValue[i] : *x < bestValue[i])) best[i] = &v, bestValue[i] = *x;
        }
    for (const Variant& v : r.variants) {
        os << "| " << v.name << (v.lossy ? " †" : !randomAccess(v) ? " ‡" : "") << " |";
        for (size_t i = 0; i < r.datasets.size(); ++i) {
            const auto x = s.value(r.datasets[i].name, v);
            if (!x)
                os << " — |";
            else if (best[i] == &v)
                os << " **" << s.text(r.datasets[i].name, v, *x) << "** |";
            else
                os << " " << s.text(r.datasets[i].name, v, *x) << " |";
        }
        os << "\n";
    }
}

}  // namespace

std::string reportMarkdown(const Results& r, const std::vector<std::string>& plots) {
    std::ostringstream os;
    auto value = [&r](const std::string& metric) {
        return [&r, metric](const std::string& ds, const Variant& v) -> std::optional<double> {
            const Row* row = r.find(ds, v.name, metric);
            return row ? std::optional<double>(row->value) : std::nullopt;
        };
    };
    auto lossless = [](const Variant& v) { return !v.lossy; };
    auto losslessRandom = [](const Variant& v) { return !v.lossy && randomAccess(v); };
    const BenchOptions& o = r.options;

    os << "# QuadStack benchmark (" << o.mode << ", scale " << fmt("%g", o.scale) << ")\n\n"
       << "Machine: " << r.machine.line() << ".\n\n"
       << (r.load.loaded ? "**LOADED RUN: every timing below was taken on a loaded machine** (" + loadLine(r) +
                               "); compare its times within the run only.\n\n"
                         : "Load: " + loadLine(r) + ".\n\n")
       << "Synthetic look-alikes of the paper's datasets and worst cases (`qs gen`, seed " << o.seed
       << ", u8), every representation measured in this one run. "
       << (o.sizesOnly ? "Sizes only (no timings).\n\n"
                       : "Times are medians: " + std::to_string(o.reps) + " builds per variant" +
                             (o.archivalReps && o.archivalReps != o.reps
                                  ? " (zstd and xz: " + std::to_string(o.archivalReps) + ")"
                                  : std::string()) +
                             ", each in its own process; " +
                             std::to_string(o.pointQueries) +
                             " point queries per kind in batches of 1000 (median batch); " +
                             std::to_string(o.columnQueries) + " column queries in batches of 64 (median batch); " +
                             std::to_string(o.decodeReps) + " full decodes. The run took " + seconds(r.seconds) +
                             " s.\n\n");

    // --- Table 1 ------------------------------------------------------------------------
    os << "## Table 1: results per dataset\n\n|  |";
    for (const DatasetInfo& d : r.datasets) os << " " << d.name << " |";
    os << "\n|---|";
    for (size_t i = 0; i < r.datasets.size(); ++i) os << "---:|";
    os << "\n| Resolution |";
    for (const DatasetInfo& d : r.datasets) os << " " << d.dims.w << " × " << d.dims.h << " × " << d.dims.d << " |";
    os << "\n| Max layers (runs per column) |";
    for (const DatasetInfo& d : r.datasets) os << " " << d.maxRuns << " |";
    os << "\n| Mean runs per column |";
    for (const DatasetInfo& d : r.datasets) os << " " << fmt("%.1f", d.meanRuns) << " |";
    os << "\n";

    auto denseBytes = [&r](const std::string& ds, const char* metric) {
        const Row* row = r.find(ds, "dense", metric);
        return row ? row->value : 0.0;
    };
    auto sizeText = [&](const char* bytesMetric) {
        return [&r, &denseBytes, bytesMetric](const std::string& ds, const Variant& v, double bpvValue) {
            const Row* b = r.find(ds, v.name, bytesMetric);
            const double bytes = b ? b->value : 0, dense = denseBytes(ds, "memory_bytes");
            std::string s = megabytes(bytes) + " / " + fmt(bpvValue < 0.1 ? "%.4f" : "%.3f", bpvValue);
            if (dense > 0) s += " (" + fmt(bytes / dense < 0.1 ? "%.2f" : "%.1f", 100.0 * bytes / dense) + "%)";
            return s;
        };
    };
    auto plain = [](std::string (*f)(double)) {
        return [f](const std::string&, const Variant&, double x) { return f(x); };
    };
    // A timing: the median, then [min–max] over its samples.
    auto spread = [&r](const char* metric, std::string (*f)(double)) {
        return [&r, metric, f](const std::string& ds, const Variant& v, double x) {
            const Row* row = r.find(ds, v.name, metric);
            std::string s = f(x);
            if (row && row->min && row->max && row->samples > 1) s += " [" + f(*row->min) + "–" + f(*row->max) + "]";
            return s;
        };
    };
    if (!o.sizesOnly)
        writeSection(os, r,
                     {"Construction time [s: median [min–max] of the builds]", value("build_s"), spread("build_s", seconds),
                      [](const Variant& v) { return !v.lossy && v.representation != "dense"; }});
    writeSection(os, r, {"Memory size [MB / bpv (ratio to dense)]", value("memory_bpv"), sizeText("memory_bytes"),
                         losslessRandom});
    writeSection(os, r, {"File size [MB / bpv (ratio to dense)]", value("file_bpv"), sizeText("file_bytes"), lossless});
    if (!o.sizesOnly) {
        writeSection(os, r, {"Peak memory of the build [MB]", value("build_peak_bytes"), plain(megabytes),
                             [](const Variant& v) { return !v.lossy && v.representation != "dense"; }});
        writeSection(os, r, {"Point query, random [ns: median [min–max] batch]", value("point_random_ns"),
                             spread("point_random_ns", general), losslessRandom});
        writeSection(os, r, {"Point query, coherent [ns: median [min–max] batch]", value("point_coherent_ns"),
                             spread("point_coherent_ns", general), losslessRandom});
        writeSection(os, r, {"Column query, 1 × 1 × d box decode [M voxels/s: median [min–max] batch]",
                             value("column_decode_mvoxel_s"), spread("column_decode_mvoxel_s", general), losslessRandom,
                             true});
        writeSection(os, r, {"Full decode [M voxels/s: median [min–max] of the decodes]", value("decode_mvoxel_s"),
                             spread("decode_mvoxel_s", general), lossless, true});
        // ms/frame (M rays/s): the median over the five standard views.
        auto frameText = [&r](const char* mode) {
            return [&r, mode](const std::string& ds, const Variant& v, double ms) {
                const Row* m = r.find(ds, v.name, std::string("render_") + mode + "_mrays_s");
                const Row* t = r.find(ds, v.name, std::string("render_") + mode + "_ms");
                std::string s = general(ms);
                if (t && t->min && t->max && t->samples > 1) s += " [" + general(*t->min) + "–" + general(*t->max) + "]";
                return s + (m ? " (" + general(m->value) + ")" : std::string());
            };
        };
        const std::string frame = std::to_string(o.renderWidth) + " × " + std::to_string(o.renderHeight);
        writeSection(os, r, {"Rendering, surface mode, " + frame + " [ms / frame: median [fastest–slowest] view (M rays/s)]",
                             value("render_surface_ms"), frameText("surface"), lossless});
        writeSection(os, r, {"Rendering, composite mode, " + frame + " [ms / frame: median [fastest–slowest] view (M rays/s)]",
                             value("render_composite_ms"), frameText("composite"), lossless});
    }
    os << "\n† lossy (not ranked); ‡ no random access (archival; not ranked for memory size or queries). Bold: the "
          "best lossless candidate of each dataset column (for construction and peak memory, dense — a copy — is "
          "not ranked). MB = 10^6 bytes; bpv = bits per voxel; ratios are to the dense u8 grid. Memory size is "
          "what the representation holds to answer queries; the file is what `save()` writes (QuadStack without "
          "its optional mipmaps: see the breakdown below).\n\n";

    // --- docs/ARCHITECTURE.md §9 targets ------------------------------------------------------------
    const Variant* qsv = findVariant(r, "quadstack");
    if (qsv) {
        os << "## docs/ARCHITECTURE.md §9 targets, as ratios in this run (variant `quadstack`)\n\n|  |";
        for (const DatasetInfo& d : r.datasets) os << " " << d.name << " |";
        os << "\n|---|";
        for (size_t i = 0; i < r.datasets.size(); ++i) os << "---:|";
        os << "\n";
        auto get = [&r](const std::string& ds, const std::string& rep,
                        const std::string& metric) -> std::optional<double> {
            const Row* row = r.find(ds, rep, metric);
            return row ? std::optional<double>(row->value) : std::nullopt;
        };
        using Check = std::optional<std::pair<double, bool>>;  // (value, target met)
        auto line = [&](const std::string& title, const std::function<Check(const DatasetInfo&)>& f,
                        const char* format) {
            os << "| " << title << " |";
            for (const DatasetInfo& d : r.datasets) {
                const auto x = f(d);
                if (!x)
                    os << " — |";
                else
                    os << " " << fmt(format, x->first) << (x->second ? " ✓" : " ✗") << " |";
            }
            os << "\n";
        };
        // QuadStack's metric over the smallest of the random-access baselines' (< 1 passes).
        auto vsBaselines = [&](const char* metric) {
            return [&get, metric](const DatasetInfo& d) -> Check {
                const auto q = get(d.name, "quadstack", metric);
                std::optional<double> best;
                for (const char* b : {"sbr", "octree", "gigavoxels", "block444", "openvdb"})
                    if (const auto x = get(d.name, b, metric); x && (!best || *x < *best)) best = x;
                if (!q || !best) return std::nullopt;
                return std::pair{*q / *best, *q < *best};
            };
        };
        // QuadStack's metric over another variant's, or over a fixed bound (ratio <= limit passes).
        auto ratio = [&](const char* metric, const char* other, double limit) {
            return [&get, metric, other, limit](const DatasetInfo& d) -> Check {
                const auto q = get(d.name, "quadstack", metric), x = get(d.name, other, metric);
                if (!q || !x) return std::nullopt;
                return std::pair{*q / *x, *q <= limit * *x};
            };
        };
        auto bound = [&](const char* metric, double limit, bool atLeast) {
            return [&get, metric, limit, atLeast](const DatasetInfo& d) -> Check {
                const auto x = get(d.name, "quadstack", metric);
                if (!x) return std::nullopt;
                return std::pair{*x, atLeast ? *x >= limit : *x <= limit};
            };
        };
        line("file / smallest random-access baseline file (< 1)", vsBaselines("file_bytes"), "%.2f");
        line("memory / smallest random-access baseline memory (< 1)", vsBaselines("memory_bytes"), "%.2f");
        line("file / zstd -19 file (≤ 2)", ratio("file_bytes", "zstd", 2), "%.2f");
        if (!o.sizesOnly) {
            line("build M voxels/s (≥ 100)", bound("build_mvoxel_s", 100, true), "%.0f");
            line("build time / SBR build time (≤ 3)", ratio("build_s", "sbr", 3), "%.2f");
            line("peak build memory / (input + 2 × memory size) (≤ 1)", [&](const DatasetInfo& d) -> Check {
                const auto p = get(d.name, "quadstack", "build_peak_bytes");
                const auto m = get(d.name, "quadstack", "memory_bytes");
                if (!p || !m) return std::nullopt;
                const double limit = double(d.voxels) + 2 * *m;  // u8 input
                return std::pair{*p / limit, *p <= limit};
            }, "%.2f");
            line("random point query ns (≤ 150)", bound("point_random_ns", 150, false), "%.0f");
            line("column runs M voxels/s (≥ 10)", bound("column_runs_mvoxel_s", 10, true), "%.0f");
            line("column box decode M voxels/s (≥ 10)", bound("column_decode_mvoxel_s", 10, true), "%.0f");
        }
        os << "\nThe point-query target is stated for a volume of about 100 M voxels; voxels per dataset:";
        for (const DatasetInfo& d : r.datasets)
            os << " " << d.name << " " << fmt("%.1f M", double(d.voxels) / 1e6) << ";";
        os << " rendering is the median over the five standard views (CPU ray casters, all threads).\n\n";

        // --- Table 2 ---------------------------------------------------------------------
        if (r.find(r.datasets.empty() ? "" : r.datasets[0].name, "quadstack", "qs_tree_attr_bytes")) {
            os << "## QuadStack memory breakdown (the paper's Table 2, variant `quadstack`, mipmaps built)\n\n"
               << "| dataset | tree + attributes [MB (%)] | heightfields [MB raw / stored (%)] | bricks [MB (%)] | mipmaps "
                  "[MB (%)] | total [MB / bpv] |\n|---|---:|---:|---:|---:|---:|\n";
            for (const DatasetInfo& d : r.datasets) {
                auto qs = [&](const char* metric) { return get(d.name, "quadstack", metric); };
                const auto t = qs("qs_tree_attr_bytes");
                const auto hr = qs("qs_hf_raw_bytes");
                const auto hs = qs("qs_hf_stored_bytes");
                const auto m = qs("qs_mipmap_bytes");
                const double br = qs("qs_brick_bytes").value_or(0);  // 0: a run without bricks
                if (!t || !hr || !hs || !m) continue;
                const double total = *t + *hs + br + *m;
                auto pct = [&](double x) { return fmt("%.0f%%", total > 0 ? 100.0 * x / total : 0.0); };
                os << "| " << d.name << " | " << megabytes(*t) << " (" << pct(*t) << ") | " << megabytes(*hr) << " / "
                   << megabytes(*hs) << " (" << pct(*hs) << ") | " << megabytes(br) << " (" << pct(br) << ") | "
                   << megabytes(*m) << " (" << pct(*m) << ") | "
                   << megabytes(total) << " / " << fmt("%.3f", total * 8 / double(d.voxels)) << " |\n";
            }
            os << "\n";
        }
        if (r.find(r.datasets.empty() ? "" : r.datasets[0].name, "quadstack", "qs_file_hf_bytes")) {
            os << "## QuadStack compact file breakdown (what `qs convert` writes: codec 6 heightfields, LZMA2 sections; "
                  "the same mipmaps)\n\nEach part's bytes in the compact file, its share of the file, and in brackets "
                  "its size in memory (the table above) over its size in the file.\n\n"
               << "| dataset | tree + attributes [MB (%) (÷)] | heightfields [MB (%) (÷)] | bricks [MB (%) (÷)] | "
                  "mipmaps [MB (%) (÷)] | file [MB / bpv] |\n|---|---:|---:|---:|---:|---:|\n";
            for (const DatasetInfo& d : r.datasets) {
                auto qs = [&](const char* metric) { return get(d.name, "quadstack", metric); };
                const auto t = qs("qs_file_tree_attr_bytes"), h = qs("qs_file_hf_bytes"), b = qs("qs_file_brick_bytes"),
                           m = qs("qs_file_mipmap_bytes"), f = qs("qs_file_with_mipmaps_bytes");
                // Their sizes in memory, as in the table above.
                const auto mt = qs("qs_tree_attr_bytes"), mh = qs("qs_hf_stored_bytes"), mb = qs("qs_brick_bytes"),
                           mm = qs("qs_mipmap_bytes");
                if (!t || !h || !b || !m || !f) continue;
                auto cell = [&](double x, std::optional<double> mem) {
                    std::string c = megabytes(x) + " (" + fmt("%.0f%%", *f > 0 ? 100.0 * x / *f : 0.0) + ")";
                    if (mem && x > 0) c += " (" + fmt("%.1f", *mem / x) + ")";
                    return c;
                };
                os << "| " << d.name << " | " << cell(*t, mt) << " | " << cell(*h, mh) << " | " << cell(*b, mb) << " | "
                   << cell(*m, mm) << " | " << megabytes(*f) << " / " << fmt("%.3f", *f * 8 / double(d.voxels))
                   << " |\n";
            }
            os << "\n";
        }
    }

    os << paperComparisonMarkdown(r);

    // --- Lossy -------------------------------------------------------------------------
    std::vector<const Variant*> family;
    for (const char* n : {"quadstack", "quadstack-e1", "quadstack-e2"})
        if (const Variant* v = findVariant(r, n)) family.push_back(v);
    if (family.size() > 1) {
        os << "## Lossy heights: size against error\n\nFile bpv; in brackets the largest voxel error (voxels along z) "
              "and the share of voxels changed, measured by decoding and comparing with the input.\n\n| dataset |";
        for (const Variant* v : family) os << " " << v->name << " |";
        os << "\n|---|";
        for (size_t i = 0; i < family.size(); ++i) os << "---:|";
        os << "\n";
        for (const DatasetInfo& d : r.datasets) {
            os << "| " << d.name << " |";
            for (const Variant* v : family) {
                const Row* b = r.find(d.name, v->name, "file_bpv");
                const Row* e = r.find(d.name, v->name, "max_voxel_error");
                const Row* c = r.find(d.name, v->name, "changed_pct");
                os << " " << (b ? fmt("%.4f", b->value) : "—");
                if (e && c) os << " (" << fmt("%.0f", e->value) << ", " << fmt("%.2f%%", c->value) << ")";
                os << " |";
            }
            os << "\n";
        }
        os << "\n";
    }

    if (!plots.empty()) {
        os << "## Plots\n\n";
        for (const std::string& p : plots) os << "![" << p << "](" << p << ")\n";
        os << "\n";
    }
    if (!r.failures.empty()) {
        os << "## Failures\n\n";
        for (const std::string& f : r.failures) os << "- " << f << "\n";
        os << "\n";
    }
    return os.str();
}

}  // namespace qs::bench
