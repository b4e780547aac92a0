// QuadStack benchmark suite — `qs bench compare A/ B/`: the ratios of two runs from their
// results.json. Sizes are deterministic and must match exactly; timings are compared
// with their spreads (min and max over the samples of each run), so that a difference
// the noise of either run explains is not called a change.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "qs/bench/harness.h"

namespace qs::bench {

namespace {

struct RunRow {
    std::string dataset, representation, metric, unit;
    double value = 0;
    uint32_t samples = 1;
    std::optional<double> min, max;
};

struct Run {
    bool loaded = false;
    std::map<std::string, std::string> dims;  // dataset -> "WxHxD"
    std::vector<RunRow> rows;
};

Expected<Run> readRun(const std::string& dir) {
    const std::string path = dir + "/results.json";
    std::ifstream f(path);
    if (!f) return Status(ErrorCode::kIoError, "cannot read '" + path + "' (a folder written by qs bench)");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
        return Status(ErrorCode::kParseError, "'" + path + "' is not valid JSON: " + e.what());
    }
    Run run;
    try {
        if (j.contains("load") && j["load"].contains("loaded")) run.loaded = j["load"]["loaded"].get<bool>();
        if (j.contains("datasets") && j["datasets"].is_array())
            for (const auto& d : j["datasets"]) {
                const auto v = d.at("dims").get<std::vector<uint64_t>>();
                std::string t;
                for (uint64_t x : v) t += (t.empty() ? "" : "x") + std::to_string(x);
                run.dims[d.at("name").get<std::string>()] = t;
            }
        if (!j.contains("rows") || !j["rows"].is_array())
            return Status(ErrorCode::kCorrupt, "'" + path + "' has no \"rows\" array");
        for (const auto& x : j["rows"]) {
            RunRow r;
            r.dataset = x.at("dataset").get<std::string>();
            r.representation = x.at("representation").get<std::string>();
            r.metric = x.at("metric").get<std::string>();
            r.unit = x.at("unit").get<std::string>();
            r.value = x.at("value").get<double>();
            if (x.contains("samples")) r.samples = x["samples"].get<uint32_t>();
            if (x.contains("min")) r.min = x["min"].get<double>();
            if (x.contains("max")) r.max = x["max"].get<double>();
            if (x.contains("loaded") && x["loaded"].get<bool>()) run.loaded = true;
            run.rows.push_back(std::move(r));
        }
    } catch (const nlohmann::json::exception& e) {
        return Status(ErrorCode::kCorrupt, "'" + path + "': a row is malformed: " + e.what());
    }
    return run;
}

// Deterministic rows: sizes, counts and the lossy errors (not timings, not the build's
// peak memory, which depends on the allocator's and kernel's state).
bool isSize(const RunRow& r) {
    if (r.metric == "build_peak_bytes" || r.metric == "build_own_bytes" || r.metric == "build_hwm_reset") return false;
    if (r.metric.rfind("qs_", 0) == 0 && r.unit == "s") return false;
    return r.unit == "bytes" || r.unit == "voxels" || r.unit == "bpv" || r.unit == "runs" || r.unit == "count" ||
           r.metric == "changed_pct" || r.metric == "memory_pct_dense" || r.metric == "file_pct_dense";
}

bool lowerIsBetter(const std::string& unit) { return unit == "s" || unit == "ms" || unit == "us" || unit == "ns"; }

std::string num(double v) {
    char buf[40];
    if (v == std::floor(v) && std::fabs(v) < 1e15)
        std::snprintf(buf, sizeof buf, "%.0f", v);
    else
        std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

std::string spread(double v, const std::optional<double>& lo, const std::optional<double>& hi) {
    std::string s = num(v);
    if (lo && hi) s += " [" + num(*lo) + "–" + num(*hi) + "]";
    return s;
}

}  // namespace

Expected<Comparison> compareRuns(const std::string& dirA, const std::string& dirB, const CompareOptions& o) {
    QS_ASSIGN_OR_RETURN(Run a, readRun(dirA));
    QS_ASSIGN_OR_RETURN(Run b, readRun(dirB));
    Comparison c;
    c.a = dirA, c.b = dirB;
    c.aLoaded = a.loaded, c.bLoaded = b.loaded;
    using Key = std::tuple<std::string, std::string, std::string>;
    std::map<Key, const RunRow*> inB;
    for (const RunRow& r : b.rows) inB[{r.dataset, r.representation, r.metric}] = &r;
    std::map<Key, bool> seenA;
    // A dataset generated at other dims is another dataset: one size change, its rows skipped.
    std::map<std::string, bool> otherDims;
    for (const auto& [ds, dims] : a.dims)
        if (const auto it = b.dims.find(ds); it != b.dims.end() && it->second != dims) {
            otherDims[ds] = true;
            ++c.sizesCompared, ++c.sizesChanged;
            c.datasetsChanged.push_back(ds + ": " + dims + " -> " + it->second);
        }
    for (const RunRow& ra : a.rows) {
        const Key k{ra.dataset, ra.representation, ra.metric};
        seenA[k] = true;
        if (otherDims.count(ra.dataset)) continue;
        const auto it = inB.find(k);
        const std::string name = ra.dataset + "/" + (ra.representation.empty() ? "-" : ra.representation) + "/" + ra.metric;
        if (it == inB.end()) {
            c.onlyA.push_back(name);
            continue;
        }
        const RunRow& rb = *it->second;
        ComparedRow x;
        x.dataset = ra.dataset, x.representation = ra.representation, x.metric = ra.metric, x.unit = ra.unit;
        x.a = ra.value, x.b = rb.value;
        x.aMin = ra.min, x.aMax = ra.max, x.bMin = rb.min, x.bMax = rb.max;
        x.ratio = ra.value != 0 ? rb.value / ra.value : (rb.value == 0 ? 1 : 0);
        if (isSize(ra)) {
            x.size = true;
            x.changed = ra.value != rb.value;
            ++c.sizesCompared;
            if (x.changed) ++c.sizesChanged;
        } else if (isTimingUnit(ra.unit)) {
            ++c.timingsCompared;
            // Judged only with a spread on both sides (a single sample has none).
            if (lowerIsBetter(ra.unit) && ra.max && rb.min && ra.samples > 1 && rb.samples > 1) {
                x.slower = rb.value > *ra.max * (1 + o.tolerance) && *rb.min > ra.value;
                x.faster = ra.value > *rb.max * (1 + o.tolerance) && *ra.min > rb.value;
                if (x.slower) ++c.slower;
                if (x.faster) ++c.faster;
            }
        }
        c.rows.push_back(std::move(x));
    }
    for (const RunRow& rb : b.rows)
        if (!seenA.count({rb.dataset, rb.representation, rb.metric}) && !otherDims.count(rb.dataset))
            c.onlyB.push_back(rb.dataset + "/" + (rb.representation.empty() ? "-" : rb.representation) + "/" + rb.metric);
    return c;
}

std::string comparisonText(const Comparison& c, bool all) {
    std::ostringstream os;
    os << "A: " << c.a << (c.aLoaded ? " (LOADED: its timings were taken on a loaded machine)" : "") << "\n"
       << "B: " << c.b << (c.bLoaded ? " (LOADED: its timings were taken on a loaded machine)" : "") << "\n";
    os << "sizes: " << c.sizesCompared << " compared, " << c.sizesChanged << " changed\n";
    for (const std::string& d : c.datasetsChanged) os << "  DATASET CHANGED (other dims, its rows not compared) " << d << "\n";
    for (const ComparedRow& r : c.rows)
        if (r.size && r.changed)
            os << "  SIZE CHANGED " << r.dataset << "/" << r.representation << "/" << r.metric << ": " << num(r.a)
               << " -> " << num(r.b) << " " << r.unit << " (x" << num(r.ratio) << ")\n";
    os << "timings: " << c.timingsCompared << " compared, " << c.slower << " slower, " << c.faster
       << " faster beyond their spreads (B / A of the medians; [min–max]; single samples are not judged)\n";
    for (const ComparedRow& r : c.rows) {
        if (r.size || !isTimingUnit(r.unit)) continue;
        if (!all && !r.slower && !r.faster) continue;
        os << "  " << (r.slower ? "SLOWER " : r.faster ? "faster " : "       ") << r.dataset << "/" << r.representation
           << "/" << r.metric << ": " << spread(r.a, r.aMin, r.aMax) << " -> " << spread(r.b, r.bMin, r.bMax) << " "
           << r.unit << " (x" << num(r.ratio) << ")\n";
    }
    if (!c.onlyA.empty() || !c.onlyB.empty())
        os << "rows only in A: " << c.onlyA.size() << ", only in B: " << c.onlyB.size() << "\n";
    os << (c.failed() ? "DIFFERENT: " : "same: ") << c.sizesChanged << " sizes changed, " << c.slower
       << " timings slower\n";
    return os.str();
}

std::string comparisonJson(const Comparison& c) {
    nlohmann::json j;
    j["a"] = c.a, j["b"] = c.b;
    j["a_loaded"] = c.aLoaded, j["b_loaded"] = c.bLoaded;
    j["sizes_compared"] = c.sizesCompared, j["sizes_changed"] = c.sizesChanged;
    j["timings_compared"] = c.timingsCompared, j["slower"] = c.slower, j["faster"] = c.faster;
    j["failed"] = c.failed();
    j["only_a"] = c.onlyA, j["only_b"] = c.onlyB;
    j["datasets_changed"] = c.datasetsChanged;
    j["rows"] = nlohmann::json::array();
    for (const ComparedRow& r : c.rows) {
        nlohmann::json x = {{"dataset", r.dataset}, {"representation", r.representation}, {"metric", r.metric},
                            {"unit", r.unit},       {"a", r.a},                         {"b", r.b},
                            {"ratio", r.ratio},     {"kind", r.size ? "size" : isTimingUnit(r.unit) ? "timing" : "other"}};
        if (r.aMin) x["a_min"] = *r.aMin;
        if (r.aMax) x["a_max"] = *r.aMax;
        if (r.bMin) x["b_min"] = *r.bMin;
        if (r.bMax) x["b_max"] = *r.bMax;
        if (r.size) x["changed"] = r.changed;
        if (isTimingUnit(r.unit)) x["slower"] = r.slower, x["faster"] = r.faster;
        j["rows"].push_back(std::move(x));
    }
    return j.dump(1) + "\n";
}

}  // namespace qs::bench
