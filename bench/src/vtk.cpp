// QuadStack benchmark suite — VTK's GPU volume ray caster as the rendering peer (the
// paper's "VTK (Voxel Grid)" row): bench/vtk/render_vtk.py renders the dense grid with the
// same five views, image size and transfer function as the suite's ray casters, in a
// Python with the `vtk` wheel, off screen (EGL; llvmpipe without a GPU). The parent writes
// the volume and a spec, runs the script, and turns its per-view medians into rows of
// representation "vtk".
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "child.h"
#include "qs/bench/harness.h"
#include "qs/io.h"

namespace qs::bench::detail {

bool pythonImportsImpl(const std::string& python, const std::string& module, std::string& why) {
    if (python.empty()) {
        why = "no Python given";
        return false;
    }
    const auto [out, rc] = capture(shellQuote(python) + " -c " + shellQuote("import " + module) + " 2>/dev/null");
    if (rc != 0) {
        why = python + " cannot import " + module + " (bench/plots/requirements.txt installs it)";
        return false;
    }
    return true;
}

Expected<nlohmann::json> runPythonPeer(const std::string& what, const std::string& envPrefix,
                                       const std::string& python, const std::string& script, const std::string& workDir,
                                       const std::string& stem, const VolumeView& volume, nlohmann::json spec) {
    namespace fs = std::filesystem;
    const std::string dir = workDir.empty() ? fs::temp_directory_path().string() : workDir;
    std::error_code ec;
    fs::create_directories(dir, ec);
    const std::string raw = dir + "/" + stem + "-input.raw", specPath = dir + "/" + stem + "-spec.json";
    struct Cleanup {
        std::string a, b;
        ~Cleanup() {
            std::error_code e;
            std::filesystem::remove(a, e);
            std::filesystem::remove(b, e);
        }
    } cleanup{raw, specPath};
    QS_RETURN_IF_ERROR(writeFileAtomic(raw, std::span(volume.data(), volume.byteSize())));
    const Dims& d = volume.dims();
    spec["raw"] = raw;
    spec["dims"] = {d.w, d.h, d.d};
    spec["type"] = std::string(attrTypeName(volume.type()));
    const std::string text = spec.dump();
    QS_RETURN_IF_ERROR(writeFileAtomic(specPath, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size())));
    const auto [out, rc] = capture(envPrefix + shellQuote(python) + " " + shellQuote(script) + " " + shellQuote(specPath));
    if (rc != 0) return Status(ErrorCode::kIoError, what + ": " + script + " exited with " + std::to_string(rc));
    try {
        const size_t last = out.size() < 2 ? std::string::npos : out.rfind('\n', out.size() - 2);
        return nlohmann::json::parse(out.substr(last == std::string::npos ? 0 : last + 1));
    } catch (const std::exception& e) {
        return Status(ErrorCode::kParseError, what + ": cannot read the script's output: " + e.what());
    }
}

Status renderVtk(const BenchOptions& o, const std::string& dataset, const VolumeView& volume,
                 const TransferFunction& tf, std::vector<Row>& rows, std::string& info) {
    const Dims& d = volume.dims();
    nlohmann::json j;
    j["width"] = o.renderWidth, j["height"] = o.renderHeight;
    j["frames"] = o.vtkFrames;
    if (!o.imageDir.empty()) j["images"] = o.imageDir + "/" + dataset;
    for (uint32_t v = 0; v < kStandardViewCount; ++v) {
        QS_ASSIGN_OR_RETURN(Camera c, standardView(d, v));
        j["views"].push_back({{"eye", c.eye}, {"target", c.target}, {"up", c.up}, {"fov", c.fovY}});
    }
    // The transfer function of every value present.
    std::vector<uint32_t> values;
    if (attrBytes(volume.type()) <= 2) {
        std::vector<uint8_t> seen(size_t(1) << (8 * attrBytes(volume.type())), 0);
        for (uint64_t i = 0; i < d.voxels(); ++i) seen[volume.at(uint64_t(i))] = 1;
        for (uint32_t v = 0; v < seen.size(); ++v)
            if (seen[v]) values.push_back(v);
    } else {
        for (uint64_t i = 0; i < d.voxels(); ++i) values.push_back(volume.at(uint64_t(i)));
        std::sort(values.begin(), values.end());
        values.erase(std::unique(values.begin(), values.end()), values.end());
    }
    for (uint32_t v : values) {
        const TfEntry e = tf.lookup(v);
        j["tf"].push_back({{"value", v}, {"rgb", e.rgb}, {"opacity", e.opacity}, {"shown", e.shown()}});
    }
    QS_ASSIGN_OR_RETURN(const nlohmann::json r,
                        runPythonPeer("VTK", "VTK_DEFAULT_OPENGL_WINDOW=${VTK_DEFAULT_OPENGL_WINDOW:-vtkEGLRenderWindow} ",
                                      o.vtkPython, o.vtkScript, o.vtkWorkDir, dataset + ".vtk", volume, std::move(j)));
    try {
        info = "VTK " + r.at("vtk_version").get<std::string>() + ", vtkGPUVolumeRayCastMapper, " +
               r.at("window").get<std::string>() + ", " + r.at("renderer").get<std::string>();
        const double rays = double(o.renderWidth) * o.renderHeight / 1e6;
        for (const char* mode : {"surface", "composite"}) {
            std::vector<double> ms = r.at("modes").at(mode).at("ms_per_view").get<std::vector<double>>();
            if (ms.empty()) return {ErrorCode::kParseError, "VTK: no views rendered"};
            const auto [lo, hi] = std::minmax_element(ms.begin(), ms.end());
            const double med = median(ms);
            const std::string m = std::string("render_") + mode;
            Row a;
            a.dataset = dataset, a.representation = "vtk", a.metric = m + "_ms", a.unit = "ms";
            a.value = med, a.samples = uint32_t(ms.size()), a.min = *lo, a.max = *hi;
            rows.push_back(a);
            Row b = a;
            b.metric = m + "_mrays_s", b.unit = "Mrays/s";
            b.value = rays / (med / 1e3), b.min = rays / (*hi / 1e3), b.max = rays / (*lo / 1e3);
            rows.push_back(b);
        }
    } catch (const std::exception& e) {
        return {ErrorCode::kParseError, std::string("VTK: cannot read the script's output: ") + e.what()};
    }
    return Status::ok();
}

}  // namespace qs::bench::detail

namespace qs::bench {
bool vtkAvailable(const std::string& python, std::string& why) { return detail::pythonImportsImpl(python, "vtk", why); }
bool zarrAvailable(const std::string& python, std::string& why) { return detail::pythonImportsImpl(python, "zarr", why); }
}  // namespace qs::bench
