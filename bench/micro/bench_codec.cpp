// Heightfield codecs, measured (Google Benchmark).
//
// Before the timed benchmarks, prints per dataset and codec setting the deterministic
// sizes: bits per height, bpv of the core sections and of the whole file (with and
// without the MIPS section), the paper's Table 2 breakdown and the block header share,
// next to the dense grid, the SBR (compact) and zstd -19 of the dense grid.
// Timed: random access per height per codec, point queries on the 100 M-voxel volume,
// full heightfield decode, build + encode.
//
// Datasets: the layered test volumes of tests/test_support.h, 256 × 256 × 128 with 10
// layers and 512 × 512 × 400 with 12 layers (the paper's Terrain 2 size).
#include <benchmark/benchmark.h>
#include <zstd.h>

#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "qs/qs.h"
#include "test_support.h"

namespace {

using namespace qs;

struct Dataset {
    const char* name;
    Dims dims;
    uint32_t layers;
};
const Dataset kDatasets[] = {{"strata256", {256, 256, 128}, 10}, {"strata512", {512, 512, 400}, 12}};

struct Setting {
    const char* name;
    CodecChoice codec;
    uint32_t blockSize;
    uint32_t maxError;
};
const Setting kSettings[] = {{"raw", CodecChoice::kRaw, 0, 0},        {"block4", CodecChoice::kBlock, 4, 0},
                             {"block8", CodecChoice::kBlock, 8, 0},   {"block16", CodecChoice::kBlock, 16, 0},
                             {"auto", CodecChoice::kAuto, 0, 0},      {"lossyE1", CodecChoice::kAuto, 0, 1},
                             {"lossyE2", CodecChoice::kAuto, 0, 2},   {"lossyE4", CodecChoice::kAuto, 0, 4},
                             {"rice8", CodecChoice::kRice, 8, 0},     {"best", CodecChoice::kBest, 0, 0}};

const Volume& volume(int d) {
    static std::map<int, Volume> cache;
    auto it = cache.find(d);
    if (it == cache.end()) {
        test::LayeredParams p;
        p.dims = kDatasets[d].dims;
        p.layers = kDatasets[d].layers;
        p.seed = 1;
        it = cache.emplace(d, test::makeLayered(p)).first;
    }
    return it->second;
}

BuildOptions optionsFor(const Setting& s) {
    BuildOptions o;
    o.heightfields.codec = s.codec;
    o.heightfields.blockSize = s.blockSize;
    o.lossy.maxError = s.maxError;
    return o;
}

struct Built {
    QuadStack q;  // with mipmaps
    BuildStats stats;
};

const Built& built(int d, int s) {
    static std::map<std::pair<int, int>, std::unique_ptr<Built>> cache;
    auto& b = cache[{d, s}];
    if (!b) {
        b = std::make_unique<Built>();
        b->q = buildQuadStack(volume(d).view(), optionsFor(kSettings[s]), &b->stats).value();
        if (!ensureMipmaps(b->q)) std::abort();
    }
    return *b;
}

const QuadStack& quadstack(int d, int s) { return built(d, s).q; }

double bpv(uint64_t bytes, uint64_t voxels) { return double(bytes) * 8.0 / double(voxels); }

void printSizes() {
    for (int d = 0; d < int(std::size(kDatasets)); ++d) {
        const Volume& v = volume(d);
        const uint64_t voxels = v.dims().voxels();
        const Sbr sbr = buildSbr(v.view()).value();
        std::vector<uint8_t> z(ZSTD_compressBound(v.byteSize()));
        const size_t zn = ZSTD_compress(z.data(), z.size(), v.data(), v.byteSize(), 19);
        std::printf("\n%s: %ux%ux%u u8, %u layers, %llu voxels\n", kDatasets[d].name, v.dims().w, v.dims().h,
                    v.dims().d, kDatasets[d].layers, (unsigned long long)voxels);
        std::printf("  baselines: dense %.4f bpv, SBR compact %.4f bpv (random access), zstd -19 %.4f bpv (no random "
                    "access)\n",
                    8.0, bpv(sbr.compactBytes(), voxels), ZSTD_isError(zn) ? 0.0 : bpv(zn, voxels));
        std::printf("  %-8s %9s %9s %9s %9s | %10s %10s %10s %9s %9s %8s\n", "setting", "bits/h", "bpv core",
                    "bpv file", "bpv -mips", "tree+attr", "hf raw", "hf stored", "hdr share", "mipmaps", "max err");
        for (int s = 0; s < int(std::size(kSettings)); ++s) {
            const BuildStats& st = built(d, s).stats;
            const QuadStack& q = quadstack(d, s);
            const SizeBreakdown b = sizeBreakdown(q).value();
            WriteOptions bare;
            bare.writeMipmaps = false;
            const uint64_t file = serialize(q).value().size(), fileBare = serialize(q, bare).value().size();
            std::printf("  %-8s %9.4f %9.4f %9.4f %9.4f | %10llu %10llu %10llu %8.1f%% %9llu %8u\n", kSettings[s].name,
                        bpv(b.payloads, b.samples), bpv(q.coreBytes(), voxels), bpv(file, voxels),
                        bpv(fileBare, voxels), (unsigned long long)b.treeAndAttributes(),
                        (unsigned long long)b.heightfieldsRaw, (unsigned long long)b.heightfieldsCompressed(),
                        b.payloads ? 100.0 * double(b.blockHeaders) / double(b.payloads) : 0.0,
                        (unsigned long long)b.mipmaps, st.lossy.maxVoxelError);
        }
        // Table 2 for the default setting.
        const SizeBreakdown b = sizeBreakdown(quadstack(d, 4)).value();
        const double total = double(b.total());
        std::printf("  Table 2 (auto): tree + attributes %llu B (%.1f%%), heightfields %llu raw / %llu stored B (%.1f%%), "
                    "mipmaps %llu B (%.1f%%), total %llu B (100%%)\n",
                    (unsigned long long)b.treeAndAttributes(), 100.0 * b.treeAndAttributes() / total,
                    (unsigned long long)b.heightfieldsRaw, (unsigned long long)b.heightfieldsCompressed(),
                    100.0 * b.heightfieldsCompressed() / total, (unsigned long long)b.mipmaps, 100.0 * b.mipmaps / total,
                    (unsigned long long)b.total());
        std::printf("  stored heightfields (auto): directory %llu, block headers %llu, anchors %llu, residuals %llu, raw "
                    "%llu, padding %llu B; %llu blocks, %llu bilinear, %llu flat\n",
                    (unsigned long long)b.directory, (unsigned long long)b.blockHeaders,
                    (unsigned long long)b.blockAnchors, (unsigned long long)b.blockResiduals,
                    (unsigned long long)b.rawSamples, (unsigned long long)b.padding, (unsigned long long)b.blocks,
                    (unsigned long long)b.blocksBilinear, (unsigned long long)b.blocksFlat);
    }
    std::printf("\n");
    std::fflush(stdout);
}

// Random (x, y) per heightfield of the 512 volume, cycling through the heightfields.
void BM_RandomAccess(benchmark::State& state) {
    const QuadStack& q = quadstack(1, int(state.range(0)));
    const auto& s = q.sections();
    const auto domains = heightfieldDomains(q);
    std::vector<uint32_t> records;
    for (uint32_t i = 0; i < q.heightfieldCount(); ++i)
        if (domains[i].w) records.push_back(i);
    constexpr size_t kPoints = 1 << 16;
    std::mt19937 rng(7);
    std::vector<std::array<uint32_t, 3>> pts(kPoints);
    for (auto& p : pts) {
        const uint32_t r = records[rng() % records.size()];
        p = {r, uint32_t(rng() % domains[r].w), uint32_t(rng() % domains[r].h)};
    }
    size_t i = 0;
    uint64_t sum = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (kPoints - 1)];
        const auto& rec = s.heightfields[p[0]];
        sum += heightfieldSample(rec, s.heightfieldData.data() + rec.offset, domains[p[0]].w, p[1], p[2]);
    }
    benchmark::DoNotOptimize(sum);
    state.SetLabel(kSettings[state.range(0)].name);
}

void BM_PointQuery(benchmark::State& state) {
    const QuadStack& q = quadstack(1, int(state.range(0)));
    const Dims d = q.dims();
    constexpr size_t kPoints = 1 << 16;
    std::mt19937 rng(11);
    std::vector<std::array<uint32_t, 3>> pts(kPoints);
    for (auto& p : pts) p = {uint32_t(rng() % d.w), uint32_t(rng() % d.h), uint32_t(rng() % d.d)};
    size_t i = 0;
    uint64_t sum = 0;
    for (auto _ : state) {
        const auto& p = pts[i++ & (kPoints - 1)];
        sum += q.sampleUnchecked(p[0], p[1], p[2]);
    }
    benchmark::DoNotOptimize(sum);
    state.SetLabel(kSettings[state.range(0)].name);
}

void BM_DecodeHeightfields(benchmark::State& state) {
    const QuadStack& q = quadstack(1, int(state.range(0)));
    const auto& s = q.sections();
    const auto domains = heightfieldDomains(q);
    std::vector<uint32_t> out;
    uint64_t samples = 0;
    for (auto _ : state) {
        for (uint32_t i = 0; i < q.heightfieldCount(); ++i) {
            const layout::Rect& r = domains[i];
            if (!r.w) continue;
            out.resize(r.area());
            const auto& rec = s.heightfields[i];
            if (!decodeHeightfield(rec, s.heightfieldData.data() + rec.offset, s.heightfields[i + 1].offset - rec.offset,
                                   r.w, r.h, out))
                state.SkipWithError("decode failed");
            samples += r.area();
        }
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["heights/s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsRate);
    state.SetLabel(kSettings[state.range(0)].name);
}

void BM_Build(benchmark::State& state) {
    const Volume& v = volume(int(state.range(0)));
    const BuildOptions o = optionsFor(kSettings[state.range(1)]);
    for (auto _ : state) {
        auto q = buildQuadStack(v.view(), o);
        benchmark::DoNotOptimize(q);
    }
    state.counters["voxels/s"] =
        benchmark::Counter(double(v.dims().voxels()) * double(state.iterations()), benchmark::Counter::kIsRate);
    state.SetLabel(std::string(kDatasets[state.range(0)].name) + "/" + kSettings[state.range(1)].name);
}

void BM_BuildMipmaps(benchmark::State& state) {
    const QuadStack& q = quadstack(1, 4);
    for (auto _ : state) benchmark::DoNotOptimize(buildMipmaps(q));
}

// raw, block4, block8, block16, auto, lossyE2
void codecArgs(benchmark::internal::Benchmark* b) {
    for (int s : {0, 1, 2, 3, 4, 6, 8, 9}) b->Arg(s);
}

BENCHMARK(BM_RandomAccess)->Apply(codecArgs);
BENCHMARK(BM_PointQuery)->Apply(codecArgs);
BENCHMARK(BM_DecodeHeightfields)->Apply(codecArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Build)->ArgsProduct({{0, 1}, {0, 4, 6}})->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_BuildMipmaps)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    printSizes();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
