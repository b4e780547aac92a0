// Layer surface extraction straight from the tree against a dense decode of the same
// volume (the alternative that scans every voxel), and unit mesh sizes before and after
// simplification. Volume: seeded layered strata, 512 x 512 x 400 u8 (QS_BENCH_SMALL=1:
// 128 x 128 x 100).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "qs/convert/mesh.h"
#include "qs/qs.h"
#include "test_support.h"

namespace {

struct Fixture {
    qs::QuadStack q;
    uint32_t value = 0;  // the unit with the largest footprint
    static const Fixture& get() {
        static const std::unique_ptr<Fixture> f = [] {
            auto r = std::make_unique<Fixture>();
            qs::test::LayeredParams p;
            p.dims = std::getenv("QS_BENCH_SMALL") ? qs::Dims{128, 128, 100} : qs::Dims{512, 512, 400};
            p.layers = 10;
            p.materials = 6;
            p.seed = 7;
            const qs::Volume v = qs::test::makeLayered(p);
            r->q = qs::buildQuadStack(v.view()).value();
            uint64_t best = 0;
            for (uint32_t value : r->q.sections().palette) {
                const uint64_t n = qs::unitExtent(r->q, value).value().presentColumns();
                if (n > best && value != 0) best = n, r->value = value;
            }
            return r;
        }();
        return *f;
    }
};

void BM_LayerSurface(benchmark::State& state) {
    const Fixture& f = Fixture::get();
    for (auto _ : state) benchmark::DoNotOptimize(qs::layerSurface(f.q, f.value, qs::SurfaceSide::kTop).value());
    state.counters["columns/s"] =
        benchmark::Counter(double(f.q.dims().columns()), benchmark::Counter::kIsIterationInvariantRate);
}

// The dense route, its lower bound: decode the whole volume (argument: threads, 0 = all).
void BM_DenseDecode(benchmark::State& state) {
    const Fixture& f = Fixture::get();
    for (auto _ : state) benchmark::DoNotOptimize(f.q.decode(unsigned(state.range(0))).value());
    state.counters["columns/s"] =
        benchmark::Counter(double(f.q.dims().columns()), benchmark::Counter::kIsIterationInvariantRate);
}

// The whole dense route: decode, then scan each column for the unit's top.
void BM_DenseDecodeThenScan(benchmark::State& state) {
    const Fixture& f = Fixture::get();
    const qs::Dims d = f.q.dims();
    for (auto _ : state) {
        const qs::Volume v = f.q.decode(unsigned(state.range(0))).value();
        std::vector<double> top(d.columns(), -1);
        for (uint32_t z = 0; z < d.d; ++z)
            for (uint64_t c = 0; c < d.columns(); ++c)
                if (v.view().at(c + z * d.columns()) == f.value) top[c] = z + 1;
        benchmark::DoNotOptimize(top.data());
    }
    state.counters["columns/s"] =
        benchmark::Counter(double(d.columns()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Mesh(benchmark::State& state) {
    const Fixture& f = Fixture::get();
    const qs::UnitExtent e = qs::unitExtent(f.q, f.value).value();
    qs::convert::MeshOptions o;
    o.maxError = double(state.range(0)) / 4.0;  // voxels
    o.solid = state.range(1) != 0;
    const std::string path = (std::filesystem::temp_directory_path() / "qs_bench_mesh.ply").string();
    qs::convert::MeshStats st;
    for (auto _ : state) st = qs::convert::writeUnitMesh(path, e, nullptr, o).value();
    std::filesystem::remove(path);
    state.counters["max_error"] = o.maxError;
    state.counters["measured_error"] = st.maxError;
    state.counters["faces_before"] = double(st.facesBefore);
    state.counters["faces_after"] = double(st.facesAfter);
    state.counters["vertices_before"] = double(st.verticesBefore);
    state.counters["vertices_after"] = double(st.verticesAfter);
}

}  // namespace

BENCHMARK(BM_LayerSurface)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DenseDecode)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DenseDecodeThenScan)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mesh)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({4, 0})
    ->Args({8, 0})
    ->Args({4, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_MAIN();
