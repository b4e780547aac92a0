// QuadStack benchmark suite — the paper's Tables 1 and 2 (bench/paper/*.csv, compiled in)
// beside the rows of this run. Machines differ (the paper built on an i7-4790 and rendered
// on a GTX 970), so every figure is also given as a ratio to its own table's reference
// row — the voxel grid for sizes, the SBR for build times (the paper gives the grid no
// build time), VTK's ray caster for rendering — and "ours ÷ paper" is the ratio of the two
// ratios: the machines cancel in it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <tuple>

#include "qs/bench/harness.h"

namespace qs::bench {

namespace {

struct Figure {
    double value = 0;
    std::string text;  // as transcribed (resolution)
};

// (dataset, representation, metric) -> figure.
using PaperTable = std::map<std::tuple<std::string, std::string, std::string>, Figure>;

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> f;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            f.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur += c;
        }
    }
    f.push_back(cur);
    return f;
}

// Calls row(fields) for every data row of a compiled-in table: comment lines (#) and the
// header row skipped, rows of fewer than minFields fields too.
template <typename F>
void forEachRow(const std::string& csv, size_t minFields, F row) {
    std::istringstream in(csv);
    bool header = true;
    for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        if (header) {
            header = false;
            continue;
        }
        const auto f = splitCsv(line);
        if (f.size() >= minFields) row(f);
    }
}

const PaperTable& table1() {
    static const PaperTable t = [] {
        PaperTable m;
        forEachRow(paperTable1Csv(), 4, [&](const std::vector<std::string>& f) {
            Figure x;
            x.text = f[3];
            char* end = nullptr;
            x.value = std::strtod(f[3].c_str(), &end);
            m[{f[0], f[1], f[2]}] = x;
        });
        return m;
    }();
    return t;
}

struct Table2Row {
    double attributes = 0, hfRaw = 0, hfCompressed = 0, mipmaps = 0, total = 0;
};
std::map<std::string, Table2Row> table2() {
    std::map<std::string, Table2Row> m;
    forEachRow(paperTable2Csv(), 9, [&](const std::vector<std::string>& f) {
        auto d = [&](size_t i) { return std::strtod(f[i].c_str(), nullptr); };
        m[f[0]] = {d(1), d(3), d(4), d(6), d(8)};
    });
    return m;
}

std::optional<double> paper(const std::string& ds, const std::string& rep, const std::string& metric) {
    const auto& t = table1();
    const auto it = t.find({ds, rep, metric});
    if (it == t.end()) return std::nullopt;
    return it->second.value;
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}
std::string general(double v) {
    return v < 0.1 ? fmt("%.3f", v) : v < 10 ? fmt("%.2f", v) : v < 1000 ? fmt("%.1f", v) : fmt("%.0f", v);
}
std::string pct(double r) { return r < 0.1 ? fmt("%.2f%%", 100 * r) : r < 10 ? fmt("%.1f%%", 100 * r) : fmt("%.0f%%", 100 * r); }
std::string times(double r) { return "×" + (r < 10 ? fmt("%.2f", r) : fmt("%.1f", r)); }

// The paper's representation names and ours.
struct RepMap {
    const char* paper;
    const char* ours;  // nullptr: no counterpart
    const char* label;
};
constexpr RepMap kReps[] = {
    {"voxel_grid", "dense", "voxel grid / dense"},
    {"sbr", "sbr", "SBR / sbr"},
    {"octree", "octree", "octree / octree"},
    {"gigavoxels", "gigavoxels", "GigaVoxels / gigavoxels"},
    {"guthe_goesele", "block444", "Guthe & Goesele / block444"},
    {"quadstack", "quadstack", "QuadStack / quadstack"},
    {"vtk_voxel_grid", "vtk", "VTK (voxel grid) / vtk"},
    {"ospray_voxel_grid", nullptr, "OSPRay (voxel grid) / —"},
};

}  // namespace

std::string paperComparisonMarkdown(const Results& r) {
    // The look-alikes of each paper dataset in this run: the family itself (the harder
    // variant) and its -paper variant (the paper's layer statistics).
    const char* kDatasets[] = {"terrain1", "terrain2", "battery", "wing", "magnetic"};
    auto have = [&r](const std::string& name) -> const DatasetInfo* {
        for (const DatasetInfo& d : r.datasets)
            if (d.name == name) return &d;
        return nullptr;
    };
    bool any = false;
    for (const char* d : kDatasets) any = any || have(d) || have(std::string(d) + "-paper");
    if (!any) return "";
    auto get = [&r](const std::string& ds, const std::string& rep, const std::string& metric) -> std::optional<double> {
        const Row* row = r.find(ds, rep, metric);
        return row ? std::optional<double>(row->value) : std::nullopt;
    };
    const bool timed = !r.options.sizesOnly;
    const bool haveVtk = [&] {
        for (const Row& row : r.rows)
            if (row.representation == "vtk") return true;
        return false;
    }();

    std::ostringstream os;
    os << "## Beside the paper's Table 1\n\n"
       << "The paper's figures (Graciano et al. 2020, Table 1, transcribed in `bench/paper/table1.csv`: builds on an "
          "i7-4790, rendering on a GTX 970) beside this run's, for each look-alike of a paper dataset: the family "
          "itself (the harder variant: more runs per column than the paper's data) and its `-paper` variant (the "
          "paper's maximum layers and, inferred from its SBR size, mean runs per column; `datasets-gen/README.md`). "
          "Machines differ, so each figure is also a ratio to its own reference row: sizes to the voxel grid "
          "(dense; the ratio is the bits per voxel over 8), build times to the SBR (the paper gives the grid no build time), rendering to VTK's GPU ray "
          "caster of the voxel grid"
       << (haveVtk ? " (ours: `vtk`, VTK's vtkGPUVolumeRayCastMapper on this machine's OpenGL)"
                   : " (ours: the dense DDA, VTK was not measured in this run)")
       << ". **ours ÷ paper** is the ratio of the two ratios, in which the machines cancel: below 1, the "
          "representation is relatively smaller (faster) here than in the paper. Our rendering is composite mode "
          "(front-to-back emission–absorption, as VTK's), the median over the five standard views"
       << (timed ? " at " + std::to_string(r.options.renderWidth) + " × " + std::to_string(r.options.renderHeight)
                 : std::string())
       << "; the paper's is the mean over its five views.\n\n";

    for (const char* ds : kDatasets) {
        std::vector<const DatasetInfo*> ours;
        if (const DatasetInfo* d = have(ds)) ours.push_back(d);
        if (const DatasetInfo* d = have(std::string(ds) + "-paper")) ours.push_back(d);
        if (ours.empty()) continue;
        const auto& t = table1();
        const auto res = t.find({ds, "dataset", "resolution"});
        const auto layers = paper(ds, "dataset", "max_layers");
        os << "### " << ds << "\n\nPaper: " << (res != t.end() ? res->second.text : "?") << ", "
           << (layers ? fmt("%.0f", *layers) : "?") << " layers.";
        for (const DatasetInfo* d : ours)
            os << " `" << d->name << "`: " << d->dims.w << "×" << d->dims.h << "×" << d->dims.d << ", " << d->maxRuns
               << " max runs per column, " << fmt("%.1f", d->meanRuns) << " mean.";
        os << "\n\n| figure | paper | ÷ its reference |";
        for (const DatasetInfo* d : ours) os << " `" << d->name << "` | ÷ its reference | ours ÷ paper |";
        os << "\n|---|---:|---:|";
        for (size_t i = 0; i < ours.size(); ++i) os << "---:|---:|---:|";
        os << "\n";

        // One line: the paper's figure and ratio, and ours for each variant.
        auto line = [&](const std::string& label, std::optional<double> pv, std::optional<double> pref,
                        const std::function<std::optional<double>(const std::string&)>& ov,
                        const std::function<std::optional<double>(const std::string&)>& oref,
                        const std::function<std::string(double)>& f) {
            os << "| " << label << " | " << (pv ? f(*pv) : "—") << " | "
               << (pv && pref && *pref > 0 ? pct(*pv / *pref) : "—") << " |";
            for (const DatasetInfo* d : ours) {
                const auto v = ov(d->name), ref = oref(d->name);
                os << " " << (v ? f(*v) : "—") << " | " << (v && ref && *ref > 0 ? pct(*v / *ref) : "—") << " | ";
                if (v && ref && *ref > 0 && pv && pref && *pref > 0 && *pv > 0)
                    os << times((*v / *ref) / (*pv / *pref));
                else
                    os << "—";
                os << " |";
            }
            os << "\n";
        };
        auto mb = [](double v) { return general(v); };
        // Memory [MB] (the paper's MB; ours 10^6 bytes of memoryBytes()).
        for (const RepMap& m : kReps) {
            if (!paper(ds, m.paper, "memory") && !(m.ours && get(ours[0]->name, m.ours, "memory_bytes"))) continue;
            if (std::string(m.paper).find("_voxel_grid") != std::string::npos) continue;
            line(std::string("memory [MB], ") + m.label, paper(ds, m.paper, "memory"), paper(ds, "voxel_grid", "memory"),
                 [&, m](const std::string& n) -> std::optional<double> {
                     if (!m.ours) return std::nullopt;
                     const auto b = get(n, m.ours, "memory_bytes");
                     return b ? std::optional<double>(*b / 1e6) : std::nullopt;
                 },
                 [&](const std::string& n) -> std::optional<double> {
                     const auto b = get(n, "dense", "memory_bytes");
                     return b ? std::optional<double>(*b / 1e6) : std::nullopt;
                 },
                 mb);
        }
        if (timed) {
            for (const RepMap& m : kReps) {
                if (!paper(ds, m.paper, "build_time")) continue;
                line(std::string("build [s], ") + m.label, paper(ds, m.paper, "build_time"), paper(ds, "sbr", "build_time"),
                     [&, m](const std::string& n) { return m.ours ? get(n, m.ours, "build_s") : std::nullopt; },
                     [&](const std::string& n) { return get(n, "sbr", "build_s"); }, mb);
            }
            const std::string ref = haveVtk ? "vtk" : "dense";
            for (const RepMap& m : kReps) {
                if (!paper(ds, m.paper, "render_time") && !(m.ours && std::string(m.ours) == "dense")) continue;
                line(std::string("render [ms/frame], ") + m.label, paper(ds, m.paper, "render_time"),
                     paper(ds, "vtk_voxel_grid", "render_time"),
                     [&, m](const std::string& n) { return m.ours ? get(n, m.ours, "render_composite_ms") : std::nullopt; },
                     [&, ref](const std::string& n) { return get(n, ref, "render_composite_ms"); }, mb);
            }
        }
        os << "\n";
    }

    // --- The comparison's targets --------------------------------------------------------
    os << "### Targets against the paper's peers\n\n| dataset | quadstack memory ÷ gigavoxels memory (≤ 1) |"
       << " quadstack composite ms ÷ vtk composite ms (≤ the paper's QuadStack ÷ VTK) |\n|---|---:|---:|\n";
    for (const DatasetInfo& d : r.datasets) {
        const auto q = get(d.name, "quadstack", "memory_bytes"), g = get(d.name, "gigavoxels", "memory_bytes");
        os << "| " << d.name << " | ";
        if (q && g && *g > 0)
            os << fmt("%.3f", *q / *g) << (*q <= *g ? " ✓" : " ✗");
        else
            os << "—";
        os << " | ";
        std::string base = d.name;
        if (base.size() > 6 && base.compare(base.size() - 6, 6, "-paper") == 0) base.resize(base.size() - 6);
        const auto pq = paper(base, "quadstack", "render_time"), pv = paper(base, "vtk_voxel_grid", "render_time");
        const auto oq = get(d.name, "quadstack", "render_composite_ms"), ov = get(d.name, "vtk", "render_composite_ms");
        if (oq && ov && *ov > 0) {
            os << fmt("%.2f", *oq / *ov);
            if (pq && pv && *pv > 0) os << " (paper " << fmt("%.2f", *pq / *pv) << ")" << (*oq / *ov <= *pq / *pv ? " ✓" : " ✗");
        } else {
            os << "—";
        }
        os << " |\n";
    }
    os << "\n";

    // --- Table 2 ------------------------------------------------------------------------
    const auto t2 = table2();
    os << "## Beside the paper's Table 2 (QuadStack's memory)\n\n"
       << "MB, with the share of the total and, after the slash, the share of the own voxel grid (the paper's "
          "grid: its Table 1 memory; ours: the dense u8 grid). Ours: variant `quadstack`, mipmaps built.\n\n"
       << "| dataset | source | tree + attributes | heightfields raw | heightfields stored | bricks | mipmaps | total |\n"
       << "|---|---|---:|---:|---:|---:|---:|---:|\n";
    auto cell = [](double mbv, double total, double grid) {
        return general(mbv) + " (" + fmt("%.0f%%", total > 0 ? 100 * mbv / total : 0.0) + " / " +
               (grid > 0 ? pct(mbv / grid) : std::string("—")) + ")";
    };
    for (const char* ds : kDatasets) {
        const auto p = t2.find(ds);
        const auto grid = paper(ds, "voxel_grid", "memory");
        bool printed = false;
        if (p != t2.end() && (have(ds) || have(std::string(ds) + "-paper"))) {
            const Table2Row& x = p->second;
            const double g = grid ? *grid : 0;
            os << "| " << ds << " | paper | " << cell(x.attributes, x.total, g) << " | " << cell(x.hfRaw, x.total, g)
               << " | " << cell(x.hfCompressed, x.total, g) << " | — | " << cell(x.mipmaps, x.total, g) << " | "
               << general(x.total) << " (" << (g > 0 ? pct(x.total / g) : "—") << ") |\n";
            printed = true;
        }
        for (const std::string& name : {std::string(ds), std::string(ds) + "-paper"}) {
            if (!have(name)) continue;
            const auto tA = get(name, "quadstack", "qs_tree_attr_bytes"), hr = get(name, "quadstack", "qs_hf_raw_bytes");
            const auto hs = get(name, "quadstack", "qs_hf_stored_bytes"), mm = get(name, "quadstack", "qs_mipmap_bytes");
            const auto dense = get(name, "dense", "memory_bytes");
            const double br = get(name, "quadstack", "qs_brick_bytes").value_or(0);  // 0: a run without bricks
            if (!tA || !hr || !hs || !mm) continue;
            const double total = (*tA + *hs + br + *mm) / 1e6, g = dense ? *dense / 1e6 : 0;
            os << "| " << (printed ? "" : ds) << " | `" << name << "` | " << cell(*tA / 1e6, total, g) << " | "
               << cell(*hr / 1e6, total, g) << " | " << cell(*hs / 1e6, total, g) << " | " << cell(br / 1e6, total, g)
               << " | " << cell(*mm / 1e6, total, g)
               << " | " << general(total) << " (" << (g > 0 ? pct(total / g) : "—") << ") |\n";
            printed = true;
        }
    }
    os << "\n";
    return os.str();
}

}  // namespace qs::bench
