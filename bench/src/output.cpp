// QuadStack benchmark suite — results.csv, results.json and the committed sizes file.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qs/bench/harness.h"
#include "qs/gen/generate.h"
#include "qs/io.h"

namespace qs::bench {

namespace {

std::string number(double v) {
    char buf[40];
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15)
        std::snprintf(buf, sizeof buf, "%.0f", v);
    else
        std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string dimsText(const Dims& d) {
    return std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d);
}

std::map<std::string, Dims> dimsByDataset(const Results& r) {
    std::map<std::string, Dims> m;
    for (const DatasetInfo& d : r.datasets) m[d.name] = d.dims;
    return m;
}

Status writeText(const std::string& path, const std::string& text) {
    return writeFileAtomic(path, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

nlohmann::json machineJson(const MachineInfo& m) {
    return {{"cpu", m.cpu},           {"cores", m.cores},         {"memory_bytes", m.memoryBytes},
            {"compiler", m.compiler}, {"build_type", m.buildType}, {"build_flags", m.buildFlags},
            {"libraries", m.libraries}, {"git_commit", m.gitCommit}, {"date", m.date},
            {"load_average_at_start", m.loadAverage}, {"os", m.os}};
}

}  // namespace

std::string loadLine(const Results& r) {
    const LoadRecord& l = r.load;
    if (l.samples == 0) return "load guard: no timings (sizes only)";
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "load guard: other processes used %.2f cores at the start, at most %.2f between %u samples; limit %.2f "
                  "(%.2f per core); 1-minute load average with this run %.2f at the start, at most %.2f",
                  l.atStart, l.max, l.samples, l.limit, r.options.maxLoadPerCore, l.averageAtStart, l.averageMax);
    return std::string(buf) + (l.loaded ? "; LOADED from " + l.firstExceeded + ": every timing is marked loaded"
                                        : "; quiet");
}

Status writeCsv(const Results& r, const std::string& path) {
    std::ostringstream os;
    const MachineInfo& m = r.machine;
    os << "# qs bench " << r.options.mode << ": scale " << number(r.options.scale) << ", seed " << r.options.seed
       << ", " << r.options.reps << " builds per variant ("
       << (r.options.archivalReps ? r.options.archivalReps : r.options.reps) << " of zstd and xz), "
       << r.options.pointQueries << " point queries per kind, "
       << r.options.columnQueries << " column queries\n"
       << "# machine: " << m.cpu << ", " << m.cores << " cores, " << m.memoryBytes << " bytes RAM, " << m.os << "\n"
       << "# build: " << m.compiler << ", " << m.buildType << " " << m.buildFlags << "\n"
       << "# libraries: " << m.libraries << "\n"
       << "# commit " << m.gitCommit << ", date " << m.date << ", load average at start " << m.loadAverage << "\n"
       << "# " << loadLine(r) << "\n"
       << "dataset,dims,representation,metric,value,unit,samples,min,max,loaded\n";
    const auto dims = dimsByDataset(r);
    for (const Row& row : r.rows) {
        const auto d = dims.find(row.dataset);
        os << row.dataset << ',' << (d == dims.end() ? "" : dimsText(d->second)) << ',' << row.representation << ','
           << row.metric << ',' << number(row.value) << ',' << row.unit << ',' << row.samples << ','
           << (row.min ? number(*row.min) : "") << ',' << (row.max ? number(*row.max) : "") << ','
           << (r.load.loaded && isTimingUnit(row.unit) ? "loaded" : "") << '\n';
    }
    return writeText(path, os.str());
}

Status writeJson(const Results& r, const std::string& path) {
    nlohmann::json j;
    const BenchOptions& o = r.options;
    j["options"] = {{"mode", o.mode},
                    {"scale", o.scale},
                    {"seed", o.seed},
                    {"reps", o.reps},
                    {"archival_reps", o.archivalReps ? o.archivalReps : o.reps},
                    {"point_queries", o.pointQueries},
                    {"column_queries", o.columnQueries},
                    {"decode_reps", o.decodeReps},
                    {"threads", o.threads},
                    {"sizes_only", o.sizesOnly}};
    j["machine"] = machineJson(r.machine);
    j["load"] = {{"limit", r.load.limit},
                 {"max_load_per_core", o.maxLoadPerCore},
                 {"at_start", r.load.atStart},
                 {"max", r.load.max},
                 {"measure", "cores used by other processes (/proc/stat minus getrusage of the run)"},
                 {"load_average_at_start", r.load.averageAtStart},
                 {"load_average_max", r.load.averageMax},
                 {"samples", r.load.samples},
                 {"loaded", r.load.loaded},
                 {"first_exceeded", r.load.firstExceeded}};
    j["rendering"] = o.renderWidth && o.renderHeight
                         ? "CPU ray casters, " + std::to_string(o.renderWidth) + "x" + std::to_string(o.renderHeight) +
                               ", the five standard views (qs/render.h), median over the views"
                         : std::string("not measured (--render-size 0x0)");
    j["peak_memory_method"] =
        "each build in a forked child: malloc_trim, resident set R0 from /proc/self/statm, high-water mark reset "
        "to R0 via /proc/self/clear_refs; peak = input bytes + (wait4 ru_maxrss - R0)";
    j["seconds"] = r.seconds;
    j["vtk"] = r.vtkInfo;
    for (const Variant& v : r.variants)
        j["variants"].push_back({{"name", v.name},
                                 {"representation", v.representation},
                                 {"lossy", v.lossy},
                                 {"max_error", v.maxError},
                                 {"description", v.description}});
    for (const DatasetInfo& d : r.datasets)
        j["datasets"].push_back({{"name", d.name},
                                 {"dims", {d.dims.w, d.dims.h, d.dims.d}},
                                 {"voxels", d.voxels},
                                 {"max_runs_per_column", d.maxRuns},
                                 {"mean_runs_per_column", d.meanRuns},
                                 {"distinct_sequences", d.distinctSequences},
                                 {"seconds", d.seconds}});
    j["rows"] = nlohmann::json::array();
    for (const Row& row : r.rows) {
        nlohmann::json x = {{"dataset", row.dataset}, {"representation", row.representation},
                            {"metric", row.metric},   {"value", row.value},
                            {"unit", row.unit},       {"samples", row.samples}};
        if (row.min) x["min"] = *row.min;
        if (row.max) x["max"] = *row.max;
        if (isTimingUnit(row.unit)) x["loaded"] = r.load.loaded;
        j["rows"].push_back(std::move(x));
    }
    j["failures"] = r.failures;
    return writeText(path, j.dump(1) + "\n");
}

std::string sizesCsv(const Results& r) {
    std::ostringstream os;
    os << "# qs bench sizes: scale " << number(r.options.scale) << ", seed " << r.options.seed << ", "
       << gen::kGeneratorVersion << ", u8\n"
       << "dataset,dims,representation,memory_bytes,file_bytes,changed_voxels,max_voxel_error\n";
    for (const DatasetInfo& d : r.datasets)
        for (const Variant& v : r.variants) {
            if (v.representation == "vtk") continue;  // a renderer, no size
            auto field = [&](const char* metric) {
                const Row* row = r.find(d.name, v.name, metric);
                return row ? number(row->value) : std::string();
            };
            os << d.name << ',' << dimsText(d.dims) << ',' << v.name << ',' << field("memory_bytes") << ','
               << field("file_bytes") << ',' << field("changed_voxels") << ',' << field("max_voxel_error") << '\n';
        }
    return os.str();
}

Expected<std::string> compareSizes(const Results& r, const std::string& committedPath) {
    std::ifstream f(committedPath);
    if (!f) return Status(ErrorCode::kIoError, "cannot read the sizes file '" + committedPath + "'");
    // Lines keyed by their first three fields (dataset, dims, representation); comment
    // and header lines by themselves.
    auto keyed = [](std::istream& in) {
        std::vector<std::pair<std::string, std::string>> lines;
        for (std::string line; std::getline(in, line);) {
            if (line.empty()) continue;
            std::string key = line;
            if (line[0] != '#') {
                size_t p = 0;
                for (int i = 0; i < 3 && p != std::string::npos; ++i) p = line.find(',', p == 0 ? 0 : p + 1);
                key = line.substr(0, p);
            }
            lines.emplace_back(key, line);
        }
        return lines;
    };
    std::istringstream now(sizesCsv(r));
    const auto committed = keyed(f), measured = keyed(now);
    std::map<std::string, std::string> committedByKey(committed.begin(), committed.end());
    std::map<std::string, std::string> measuredByKey(measured.begin(), measured.end());
    std::string diff;
    for (const auto& [key, line] : measured) {
        const auto it = committedByKey.find(key);
        if (it == committedByKey.end())
            diff += "  new:       " + line + "\n";
        else if (it->second != line)
            diff += "  committed: " + it->second + "\n  measured:  " + line + "\n";
    }
    // Rows of datasets this run measured that it did not produce (a run over fewer
    // datasets is compared on those only).
    auto measuredDataset = [&](const std::string& key) {
        const std::string ds = key.substr(0, key.find(','));
        for (const DatasetInfo& d : r.datasets)
            if (d.name == ds) return true;
        return key[0] == '#' || ds == "dataset";
    };
    for (const auto& [key, line] : committed)
        if (!measuredByKey.count(key) && measuredDataset(key)) diff += "  missing:   " + line + "\n";
    return diff;
}

}  // namespace qs::bench
