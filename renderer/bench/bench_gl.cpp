// qs_bench_gl: the OpenGL ray casters on the synthetic families in one run — the QuadStack
// ray caster on the file's sections against the dense-grid baseline (3D texture, DDA),
// same camera and transfer function — over the five standard views and both modes.
// Prints per family, view and mode the median ms/frame (dispatch to completion, no
// readback) and M rays/s of each, their ratio, the GPU memory each holds (QuadStack GL's
// brick pool on a line per family), and the pixels where the two images differ beyond
// 1/255 or in depth. The QuadStacks are the default builds (brick leaves where they pay).
// Optionally writes a CSV.
//
//   qs_bench_gl [--scale 0.25] [--families strata,terrain1,...] [--size 1280x720]
//               [--frames 3] [--views 0,1,2,3,4] [--modes surface,composite] [--csv out.csv]
//               [--steps N]   (QuadStack GL steps per ray and dispatch; "disp" = dispatches a frame)
// The CSV also counts the pixels where the QuadStack image shows something (hit_pixels).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "qs/gen/generate.h"
#include "qs/gl/context.h"
#include "qs/gl/raycaster.h"
#include "qs/bench/tool.h"
#include "qs/qs.h"

namespace {

using namespace qs;

const bench::tool::Checker check{"qs_bench_gl"};
using bench::tool::median;
using bench::tool::splitList;

double timeFrames(gl::RayCaster& c, const RenderSettings& s, unsigned frames) {
    check(c.dispatch(s), "warm-up frame");  // first use compiles pipeline variants on some drivers
    c.finish();
    std::vector<double> ms;
    for (unsigned i = 0; i < frames; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        check(c.dispatch(s), "frame");
        c.finish();
        ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return median(ms);
}

// Pixels where something is shown (finite depth): the rays that hit a visible voxel.
uint64_t shown(const Image& a) {
    uint64_t n = 0;
    for (const float z : a.depth) n += !std::isinf(z);
    return n;
}

uint64_t differing(const Image& a, const Image& b) {
    uint64_t n = 0;
    for (size_t i = 0; i < a.depth.size(); ++i) {
        const float da = a.depth[i], db = b.depth[i];
        bool same = (std::isinf(da) && std::isinf(db)) || std::fabs(da - db) <= 1e-4f * std::max(1.0f, db);
        for (int c = 0; c < 4; ++c) same = same && std::fabs(a.rgba[4 * i + c] - b.rgba[4 * i + c]) <= 1.0f / 255.0f;
        n += !same;
    }
    return n;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"qs_bench_gl: QuadStack GL vs dense GL ray casting on the synthetic families"};
    double scale = 0.25;
    std::string families, size = "1280x720", views = "0,1,2,3,4", modes = "surface,composite", csv;
    unsigned frames = 3;
    uint32_t steps = gl::QuadStackGl::kStepsPerDispatch;
    app.add_option("--scale", scale, "Scale of the families' dims")->default_val(0.25);
    app.add_option("--families", families, "Comma-separated families (default: all)");
    app.add_option("--size", size, "Image size WIDTHxHEIGHT")->default_val("1280x720");
    app.add_option("--frames", frames, "Timed frames per measurement (median)")->default_val(3);
    app.add_option("--views", views, "Standard views")->default_val("0,1,2,3,4");
    app.add_option("--modes", modes, "Modes")->default_val("surface,composite");
    app.add_option("--csv", csv, "Write the rows to this CSV file");
    app.add_option("--steps", steps, "QuadStack GL traversal steps per ray and dispatch")
        ->default_val(gl::QuadStackGl::kStepsPerDispatch);
    CLI11_PARSE(app, argc, argv);
    uint32_t width = 0, height = 0;
    if (std::sscanf(size.c_str(), "%ux%u", &width, &height) != 2 || !width || !height) {
        std::fprintf(stderr, "qs_bench_gl: --size must be WIDTHxHEIGHT\n");
        return 2;
    }
    auto ctx = check(gl::Context::createHeadless(), "GL context");
    std::printf("# %s; %ux%u, median of %u frames\n", ctx->description().c_str(), width, height, frames);
    std::printf("%-10s %-13s %4s %-9s %10s %10s %8s %8s %7s %10s %10s %6s %5s\n", "family", "dims", "view", "mode",
                "qs ms", "dense ms", "qs Mr/s", "dn Mr/s", "dense/qs", "qs MB", "dense MB", "diff", "disp");
    std::ofstream out;
    if (!csv.empty()) {
        out.open(csv);
        out << "family,w,h,d,view,mode,width,height,qs_ms,dense_ms,qs_mrays,dense_mrays,qs_bytes,dense_bytes,differing_pixels,"
               "qs_dispatches,hit_pixels\n";
    }
    const std::vector<std::string> fams = families.empty() ? gen::familyNames() : splitList(families);
    for (const std::string& f : fams) {
        gen::GenParams p;
        p.family = f;
        p.scale = scale;
        const Volume v = check(gen::generate(p), "generating " + f);
        const gen::FamilyInfo info = check(gen::familyInfo(f), f);
        const QuadStack q = check(buildQuadStack(v), "building " + f);
        const QuadStackRenderer cpu = check(QuadStackRenderer::create(q), "mipmaps of " + f);
        auto qgl = check(gl::QuadStackGl::create(q, cpu.mipmaps()), "QuadStack GL on " + f);
        qgl->setStepsPerDispatch(steps);
        std::printf("# %s: bricks %llu (%llu bytes of brick data in the file), brick pool %llu of the %llu bytes "
                    "QuadStack GL holds\n",
                    f.c_str(), static_cast<unsigned long long>(q.brickCount()),
                    static_cast<unsigned long long>(q.sections().brickData.size()),
                    static_cast<unsigned long long>(qgl->brickPoolBytes()),
                    static_cast<unsigned long long>(qgl->deviceBytes()));
        auto dgl = check(gl::DenseGl::create(v.view()), "dense GL on " + f);
        const Dims d = v.dims();
        std::vector<double> qsAll, dnAll;
        for (const std::string& vs : splitList(views))
            for (const std::string& ms : splitList(modes)) {
                RenderSettings s;
                s.width = width;
                s.height = height;
                s.mode = check(parseRenderMode(ms), ms);
                s.tf = TransferFunction::fromAttributes(info.attributes, info.nodata);
                s.camera = check(standardView(d, uint32_t(std::stoul(vs))), "view " + vs);
                const double tq = timeFrames(*qgl, s, frames);
                const double td = timeFrames(*dgl, s, frames);
                Image a, b;
                check(qgl->readback(a), "readback");
                check(dgl->readback(b), "readback");
                const uint64_t diff = differing(a, b);
                const double rays = double(width) * height;
                qsAll.push_back(tq);
                dnAll.push_back(td);
                const std::string dims = std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d);
                std::printf("%-10s %-13s %4s %-9s %10.1f %10.1f %8.2f %8.2f %7.2f %10.2f %10.2f %6llu %5u\n", f.c_str(),
                            dims.c_str(), vs.c_str(), ms.c_str(), tq, td, rays / (tq * 1e3), rays / (td * 1e3), td / tq,
                            double(qgl->deviceBytes()) / 1e6, double(dgl->deviceBytes()) / 1e6,
                            static_cast<unsigned long long>(diff), qgl->lastDispatches());
                std::fflush(stdout);
                if (out)
                    out << f << ',' << d.w << ',' << d.h << ',' << d.d << ',' << vs << ',' << ms << ',' << width << ','
                        << height << ',' << tq << ',' << td << ',' << rays / (tq * 1e3) << ',' << rays / (td * 1e3)
                        << ',' << qgl->deviceBytes() << ',' << dgl->deviceBytes() << ',' << diff << ','
                        << qgl->lastDispatches() << ',' << shown(a) << '\n';
            }
        std::printf("%-10s median over views and modes: QuadStack GL %.1f ms/frame, dense GL %.1f ms/frame (dense/qs %.2f)\n",
                    f.c_str(), median(qsAll), median(dnAll), median(dnAll) / median(qsAll));
    }
    return 0;
}
