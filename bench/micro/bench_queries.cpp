// Query and build hot paths not covered by bench_codec (Google Benchmark):
//   - point sample of every random-access representation through the common interface
//     (qs/convert/representation.h), random voxels, on the same volume;
//   - QuadStack column queries: the runs of a column (QuadStack::column) and a z range
//     of it (columnRange), against a 1 × 1 × d box decode of every representation;
//   - the matching of the bottom-up merge (paper §5.3, Alg. 1 generalised to four
//     children): exact and heuristic paths on layered sequences with pinch-outs.
// Dataset: the `terrain2` family of datasets-gen at scale 0.5 (256 × 256 × 200, 12
// units with a buried channel belt), seed 1.
#include <benchmark/benchmark.h>

#include <array>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "qs/convert/representation.h"
#include "qs/detail/matching.h"
#include "qs/gen/generate.h"
#include "qs/layout.h"
#include "qs/qs.h"

namespace {

using namespace qs;

const Volume& volume() {
    static const Volume v = [] {
        gen::GenParams p;
        p.family = "terrain2";
        p.scale = 0.5;
        return gen::generate(p).value();
    }();
    return v;
}

const char* const kRandomAccess[] = {"dense", "sbr", "octree", "block444", "openvdb", "quadstack"};

const convert::Representation& representation(int i) {
    static std::map<int, std::unique_ptr<convert::Representation>> cache;
    auto& r = cache[i];
    if (!r) {
        convert::RepresentationOptions o;
        o.threads = 1;  // box decodes of one column must not start workers
        r = convert::makeRepresentation(kRandomAccess[i], o).value();
        if (!r->build(volume().view())) std::abort();
    }
    return *r;
}

const QuadStack& quadstack() {
    static const QuadStack q = buildQuadStack(volume().view()).value();
    return q;
}

template <size_t N>
std::vector<std::array<uint32_t, N>> randomPoints(uint32_t seed) {
    const Dims d = volume().dims();
    std::mt19937 rng(seed);
    std::vector<std::array<uint32_t, N>> pts(1 << 16);
    for (auto& p : pts) {
        p[0] = rng() % d.w, p[1] = rng() % d.h;
        if constexpr (N == 3) p[2] = rng() % d.d;
    }
    return pts;
}

void BM_Sample(benchmark::State& state) {
    const convert::Representation& r = representation(int(state.range(0)));
    const auto pts = randomPoints<3>(11);
    size_t i = 0;
    uint64_t sum = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (pts.size() - 1)];
        sum += r.sampleUnchecked(p[0], p[1], p[2]);
    }
    benchmark::DoNotOptimize(sum);
    state.SetLabel(kRandomAccess[state.range(0)]);
}

void BM_ColumnDecode(benchmark::State& state) {
    const convert::Representation& r = representation(int(state.range(0)));
    const auto pts = randomPoints<2>(13);
    const uint32_t d = volume().dims().d;
    std::vector<uint8_t> out(d);
    size_t i = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (pts.size() - 1)];
        if (!r.decodeBoxInto(Box{p[0], p[1], 0, p[0] + 1, p[1] + 1, d}, out.data(), out.size()))
            state.SkipWithError("decode failed");
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["voxels/s"] =
        benchmark::Counter(double(d) * double(state.iterations()), benchmark::Counter::kIsRate);
    state.SetLabel(kRandomAccess[state.range(0)]);
}

void BM_ColumnRuns(benchmark::State& state) {
    const QuadStack& q = quadstack();
    const auto pts = randomPoints<2>(13);
    const uint32_t d = q.dims().d;
    std::vector<ColumnRun> runs;
    size_t i = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (pts.size() - 1)];
        if (!q.column(p[0], p[1], runs)) state.SkipWithError("column failed");
        benchmark::DoNotOptimize(runs.data());
    }
    state.counters["voxels/s"] =
        benchmark::Counter(double(d) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// A quarter of the column around its middle (a borehole interval).
void BM_ColumnRange(benchmark::State& state) {
    const QuadStack& q = quadstack();
    const auto pts = randomPoints<2>(17);
    const uint32_t d = q.dims().d, z0 = d * 3 / 8, z1 = d * 5 / 8;
    std::vector<ColumnRun> runs;
    size_t i = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (pts.size() - 1)];
        q.columnRange(p[0], p[1], z0, z1, runs);
        benchmark::DoNotOptimize(runs.data());
    }
    state.counters["voxels/s"] =
        benchmark::Counter(double(z1 - z0) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// Four children's attribute sequences of `length` layers in the same order, each child
// missing every layer with probability `pinch` percent (pinch-outs), a few with a
// wildcard in place of a layer: what the merge sees on layered data.
std::vector<std::vector<uint32_t>> childSequences(uint32_t length, uint32_t pinch, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<std::vector<uint32_t>> seqs(4);
    for (auto& s : seqs)
        for (uint32_t a = 0; a < length; ++a) {
            const uint32_t r = rng() % 100;
            if (r < pinch) continue;
            s.push_back(r < pinch + 3 ? layout::kWildcard : a);
        }
    return seqs;
}

void BM_Matching(benchmark::State& state) {
    const uint32_t length = uint32_t(state.range(0)), pinch = uint32_t(state.range(1));
    std::vector<std::vector<std::vector<uint32_t>>> sets;
    for (uint32_t s = 0; s < 64; ++s) sets.push_back(childSequences(length, pinch, s));
    size_t i = 0, heuristic = 0, runs = 0;
    for (auto _ : state) {
        const auto& set = sets[i++ & 63];
        const std::array<std::span<const uint32_t>, 4> spans{set[0], set[1], set[2], set[3]};
        const detail::Matching m = detail::matchSequences(spans);
        heuristic += !m.exact;
        ++runs;
        benchmark::DoNotOptimize(m.matches.data());
    }
    state.counters["heuristic"] = runs ? double(heuristic) / double(runs) : 0.0;
    state.SetLabel("m=" + std::to_string(length) + " pinch=" + std::to_string(pinch) + "%");
}

void randomAccessArgs(benchmark::internal::Benchmark* b) {
    for (int i = 0; i < int(std::size(kRandomAccess)); ++i) b->Arg(i);
}

BENCHMARK(BM_Sample)->Apply(randomAccessArgs);
BENCHMARK(BM_ColumnDecode)->Apply(randomAccessArgs);
BENCHMARK(BM_ColumnRuns);
BENCHMARK(BM_ColumnRange);
// m = 12 (terrain-like), 34 (battery-like), 64 (past the exact path's length limit).
BENCHMARK(BM_Matching)->ArgsProduct({{12, 34, 64}, {0, 10, 30}});

}  // namespace

BENCHMARK_MAIN();
