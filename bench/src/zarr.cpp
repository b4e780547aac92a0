// QuadStack benchmark suite — Zarr v3 as a storage peer: bench/zarr/zarr_rows.py writes
// the dense grid as one Zarr v3 array (Blosc/zstd chunks of 64³, through the `zarr`
// package) and times its queries in Python. The parent writes the volume and a spec with
// a share of the suite's own query points, runs the script and takes its rows as those of
// representation "zarr".
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "child.h"
#include "qs/bench/harness.h"
#include "qs/io.h"

namespace qs::bench::detail {

namespace {

// Zarr reads and decompresses a chunk per query (about a millisecond through Python):
// this many points of each kind and columns are timed.
constexpr size_t kZarrPoints = 1000;
constexpr size_t kZarrColumns = 100;

nlohmann::json points(const std::vector<uint32_t>& x, const std::vector<uint32_t>& y, const std::vector<uint32_t>& z,
                      size_t n) {
    nlohmann::json a = nlohmann::json::array();
    for (size_t i = 0; i < std::min(n, x.size()); ++i) a.push_back({x[i], y[i], z[i]});
    return a;
}

}  // namespace

Status measureZarr(const BenchOptions& o, const std::string& dataset, const VolumeView& volume, const QuerySet& q,
                   std::vector<Row>& rows, std::string& info) {
    nlohmann::json j;
    j["name"] = dataset;
    j["workdir"] = o.zarrWorkDir.empty() ? std::filesystem::temp_directory_path().string() : o.zarrWorkDir;
    j["nodata"] = volume.desc().nodata ? nlohmann::json(*volume.desc().nodata) : nlohmann::json(nullptr);
    j["chunk"] = 64, j["clevel"] = 9;
    j["sizes_only"] = o.sizesOnly;
    j["decodes"] = std::max<uint32_t>(1, o.decodeReps);
    j["points_random"] = points(q.rx, q.ry, q.rz, kZarrPoints);
    j["points_coherent"] = points(q.cx, q.cy, q.cz, kZarrPoints);
    j["columns"] = nlohmann::json::array();
    for (size_t i = 0; i < std::min(kZarrColumns, q.colX.size()); ++i) j["columns"].push_back({q.colX[i], q.colY[i]});
    QS_ASSIGN_OR_RETURN(const nlohmann::json r, runPythonPeer("Zarr", "", o.zarrPython, o.zarrScript, o.zarrWorkDir,
                                                             dataset + ".zarr", volume, std::move(j)));
    try {
        info = "zarr " + r.at("zarr_version").get<std::string>() + ", Blosc zstd level 9, 64^3 chunks (through Python)";
        for (const auto& x : r.at("rows")) {
            Row row;
            row.dataset = dataset, row.representation = "zarr";
            row.metric = x.at("metric").get<std::string>();
            row.unit = x.at("unit").get<std::string>();
            row.value = x.at("value").get<double>();
            if (x.contains("samples")) row.samples = x.at("samples").get<uint32_t>();
            if (x.contains("min")) row.min = x.at("min").get<double>(), row.max = x.at("max").get<double>();
            rows.push_back(std::move(row));
        }
    } catch (const std::exception& e) {
        return {ErrorCode::kParseError, std::string("Zarr: cannot read the script's output: ") + e.what()};
    }
    return Status::ok();
}

}  // namespace qs::bench::detail
