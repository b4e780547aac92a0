// qs_bench_render: direct rendering on the CPU, every ray caster in one run — QuadStack
// (libqs, on its sections), the dense 3D DDA, the octree, block444 (the baselines through
// the Representation interface) and the Embree B-rep baseline (surface mode) — on the
// synthetic dataset families, the five standard views, both modes. Prints ms/frame
// (median of --frames), M rays/s and M rays/s per thread, the memory each ray caster
// holds, the share of pixels that show something, and whether the image equals the dense
// DDA's (pixels that differ). Optionally writes a CSV and the view-0 images as PNG.
//
//   qs_bench_render [--scale 0.5] [--families strata,terrain1,...] [--size 1280x720]
//                   [--frames 3] [--threads 0] [--reprs quadstack,dense,octree,block444,embree]
//                   (quadstack-plain: QuadStack without the decoded copies and the shown extent)
//                   [--csv out.csv] [--images DIR]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "qs/convert/embree.h"
#include "qs/convert/render_io.h"
#include "qs/convert/representation.h"
#include "qs/detail/parallel.h"
#include "qs/gen/generate.h"
#include "qs/bench/tool.h"
#include "qs/qs.h"

namespace {

using namespace qs;

const bench::tool::Checker check{"qs_bench_render"};
using bench::tool::median;
using bench::tool::splitList;

uint64_t differingPixels(const Image& a, const Image& b) {
    uint64_t n = 0;
    for (size_t i = 0; i < a.depth.size(); ++i) {
        bool same = a.depth[i] == b.depth[i] || (std::isinf(a.depth[i]) && std::isinf(b.depth[i]));
        for (int c = 0; c < 4; ++c) same = same && a.rgba[4 * i + c] == b.rgba[4 * i + c];
        n += !same;
    }
    return n;
}

struct Row {
    std::string family, repr, mode;
    uint32_t view = 0;
    double ms = 0, mrays = 0, mraysPerThread = 0, shown = 0;
    uint64_t memory = 0;
    int64_t diff = -1;  // pixels that differ from dense, -1: not compared
};

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Direct rendering on the CPU: QuadStack vs dense DDA vs octree vs block444 vs Embree"};
    double scale = 0.5;
    std::string families = "strata,terrain1,terrain2,battery,wing,magnetic", size = "1280x720";
    std::string reprs = "quadstack,dense,octree,block444,embree", csvPath, imageDir;
    unsigned frames = 3, threads = 0;
    app.add_option("--scale", scale, "Scale of the families (qs gen --scale)")->default_val(0.5);
    app.add_option("--families", families, "Comma-separated families")->default_val(families);
    app.add_option("--size", size, "WIDTHxHEIGHT")->default_val(size);
    app.add_option("--frames", frames, "Frames per measurement (the median is reported)")->default_val(3);
    app.add_option("--threads", threads, "Render threads (0: all cores)")->default_val(0);
    app.add_option("--reprs", reprs, "Ray casters: quadstack, quadstack-plain (stored payloads, no shown extent), dense, octree, block444, embree")->default_val(reprs);
    app.add_option("--csv", csvPath, "Write the rows as CSV");
    app.add_option("--images", imageDir, "Write each family's view-0 images (PNG) into this folder");
    CLI11_PARSE(app, argc, argv);
    uint32_t width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%ux%u", &width, &height) != 2 || !width || !height) {
        std::fprintf(stderr, "qs_bench_render: --size must be WIDTHxHEIGHT\n");
        return 2;
    }
    const unsigned nThreads = detail::resolveThreads(threads);
    const std::vector<std::string> reprList = splitList(reprs);
    if (!imageDir.empty()) std::filesystem::create_directories(imageDir);
    std::vector<Row> rows;
    std::printf("direct rendering, %ux%u, %u threads, median of %u frames, scale %g\n\n", width, height, nThreads, frames,
                scale);
    std::printf("| family | ray caster | mode | view | ms/frame | M rays/s | M rays/s/thread | shown | memory MB | "
                "differs from dense |\n|---|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    for (const std::string& family : splitList(families)) {
        gen::GenParams gp;
        gp.family = family;
        gp.scale = scale;
        gp.threads = threads;
        const Volume volume = check(gen::generate(gp), family);
        const gen::FamilyInfo info = check(gen::familyInfo(family), family);
        const TransferFunction tf = TransferFunction::fromAttributes(info.attributes, info.nodata);
        const Dims d = volume.dims();
        std::fprintf(stderr, "%s: %ux%ux%u, building the representations\n", family.c_str(), d.w, d.h, d.d);
        std::map<std::string, std::unique_ptr<convert::Representation>> built;
        std::unique_ptr<convert::EmbreeScene> scene;
        for (const std::string& r : reprList) {
            if (r == "embree") {
                scene = check(convert::EmbreeScene::build(volume, tf, std::nullopt, threads), family + " embree");
                std::fprintf(stderr, "  embree: %llu triangles, %.2f s\n", (unsigned long long)scene->triangleCount(),
                             scene->buildSeconds());
                continue;
            }
            convert::RepresentationOptions o;
            o.threads = threads;
            // quadstack-plain: the QuadStack ray caster on the payloads as stored, without
            // the shown extent (what the decoded copies and the extent buy).
            if (r == "quadstack-plain") o.quadstackRenderer.decodedBytes = 0, o.quadstackRenderer.shownExtentBytes = 0;
            auto rep = check(convert::makeRepresentation(r == "quadstack-plain" ? "quadstack" : r, o), r);
            const Status s = rep->build(volume);
            if (!s) {
                std::fprintf(stderr, "qs_bench_render: %s %s: %s\n", family.c_str(), r.c_str(), s.message().c_str());
                return 1;
            }
            built[r] = std::move(rep);
        }
        if (!built.count("dense")) {
            auto rep = check(convert::makeRepresentation("dense"), "dense");
            if (!rep->build(volume)) return 1;
            built["dense"] = std::move(rep);
        }
        for (uint32_t view = 0; view < kStandardViewCount; ++view)
            for (RenderMode mode : {RenderMode::kSurface, RenderMode::kComposite}) {
                RenderSettings s;
                s.width = width;
                s.height = height;
                s.camera = check(standardView(d, view), "view");
                s.mode = mode;
                s.tf = tf;
                s.threads = threads;
                s.background = {1, 1, 1, 1};
                const Image reference = check(built["dense"]->render(s), "dense").image;
                for (const std::string& r : reprList) {
                    if (r == "embree" && mode != RenderMode::kSurface) continue;
                    std::vector<double> ms;
                    Image img;
                    for (unsigned f = 0; f < frames; ++f) {
                        const auto t0 = std::chrono::steady_clock::now();
                        img = r == "embree" ? check(scene->render(s), r) : check(built[r]->render(s), r).image;
                        ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                    }
                    Row row;
                    row.family = family, row.repr = r, row.mode = renderModeName(mode), row.view = view;
                    row.ms = median(ms);
                    row.mrays = double(width) * height / (row.ms * 1e3);
                    row.mraysPerThread = row.mrays / nThreads;
                    uint64_t shown = 0;
                    for (float z : img.depth) shown += std::isfinite(z);
                    row.shown = double(shown) / double(img.depth.size());
                    row.memory = r == "embree" ? scene->memoryBytes() : built[r]->renderMemoryBytes();
                    if (r != "embree") row.diff = int64_t(differingPixels(img, reference));
                    rows.push_back(row);
                    std::printf("| %s | %s | %s | %u | %.1f | %.2f | %.2f | %.0f%% | %.2f | %s |\n", family.c_str(),
                                r.c_str(), row.mode.c_str(), view, row.ms, row.mrays, row.mraysPerThread,
                                100 * row.shown, row.memory / 1e6,
                                row.diff < 0 ? "-" : std::to_string(row.diff).c_str());
                    std::fflush(stdout);
                    if (!imageDir.empty() && view == 0) {
                        const std::string path =
                            imageDir + "/" + family + "_" + r + "_" + renderModeName(mode) + ".png";
                        if (!convert::writePng(path, img)) return 1;
                    }
                }
            }
    }
    // Medians over the views per (family, ray caster, mode), and the ratios to dense.
    std::printf("\nmedians over the five views (ms/frame; ratio = dense ms / this ms; memory MB)\n\n");
    std::printf("| family | mode | ray caster | ms/frame | M rays/s/thread | vs dense | memory MB | memory vs dense |\n"
                "|---|---|---|---:|---:|---:|---:|---:|\n");
    std::map<std::tuple<std::string, std::string, std::string>, std::vector<const Row*>> groups;
    for (const Row& r : rows) groups[{r.family, r.mode, r.repr}].push_back(&r);
    for (const std::string& family : splitList(families))
        for (const char* mode : {"surface", "composite"}) {
            auto denseIt = groups.find({family, mode, "dense"});
            std::vector<double> denseMs;
            uint64_t denseMem = 0;
            if (denseIt != groups.end())
                for (const Row* r : denseIt->second) denseMs.push_back(r->ms), denseMem = r->memory;
            for (const std::string& repr : reprList) {
                auto it = groups.find({family, mode, repr});
                if (it == groups.end()) continue;
                std::vector<double> ms, mr;
                for (const Row* r : it->second) ms.push_back(r->ms), mr.push_back(r->mraysPerThread);
                const uint64_t mem = it->second.front()->memory;
                std::printf("| %s | %s | %s | %.1f | %.2f | %s | %.2f | %s |\n", family.c_str(), mode, repr.c_str(),
                            median(ms), median(mr),
                            denseMs.empty() ? "-" : (std::to_string(median(denseMs) / median(ms)).substr(0, 5) + "x").c_str(),
                            mem / 1e6,
                            denseMem ? (std::to_string(double(mem) / double(denseMem)).substr(0, 5)).c_str() : "-");
            }
        }
    if (!csvPath.empty()) {
        std::ofstream csv(csvPath);
        csv << "family,repr,mode,view,width,height,threads,ms_per_frame,mrays_per_s,mrays_per_s_per_thread,shown,"
               "memory_bytes,pixels_differing_from_dense\n";
        for (const Row& r : rows)
            csv << r.family << "," << r.repr << "," << r.mode << "," << r.view << "," << width << "," << height << ","
                << nThreads << "," << r.ms << "," << r.mrays << "," << r.mraysPerThread << "," << r.shown << ","
                << r.memory << "," << r.diff << "\n";
    }
    return 0;
}
