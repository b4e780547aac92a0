// qs_bench_core: the core figures of the library on the default synthetic strata and on a
// paper-sized volume — bpv of the in-memory QuadStack against the dense grid and the SBR,
// build time and M voxels/s beside the SBR build, random and coherent point queries and
// column-query throughput. Medians over repeated runs; ratios in the same run.
//
//   qs_bench_core [--reps N] [--queries N] [--threads N] [FAMILY[:SCALE] ...]
//   (default: strata terrain2, i.e. 256x256x128 ~10 layers and 512x512x400 ~12 layers)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "qs/bench/median.h"
#include "qs/bench/process_memory.h"
#include "qs/gen/generate.h"
#include "qs/qs.h"

namespace {

using qs::bench::median;

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Options {
    int reps = 5;
    size_t queries = 1000000;
    unsigned threads = 0;
    std::vector<std::string> datasets;
};

void runDataset(const std::string& spec, const Options& o) {
    qs::gen::GenParams gp;
    const auto colon = spec.find(':');
    gp.family = spec.substr(0, colon);
    if (colon != std::string::npos) gp.scale = std::atof(spec.c_str() + colon + 1);
    auto gen = qs::gen::generate(gp);
    if (!gen) {
        std::fprintf(stderr, "qs_bench_core: %s\n", gen.status().toString().c_str());
        std::exit(2);
    }
    const qs::Volume& v = *gen;
    const qs::Dims d = v.dims();
    const double voxels = double(d.voxels());

    std::vector<double> tSbr, tQs;
    qs::BuildStats st;
    qs::QuadStack q;
    uint64_t sbrBytes = 0;
    qs::SbrOptions so;
    so.threads = o.threads;
    qs::BuildOptions bo;
    bo.threads = o.threads;
    for (int r = 0; r < o.reps; ++r) {
        auto t0 = Clock::now();
        qs::Sbr sbr = qs::buildSbr(v.view(), so).value();
        tSbr.push_back(seconds(t0));
        sbrBytes = sbr.compactBytes();
        qs::bench::resetPeakRss();
        t0 = Clock::now();
        q = qs::buildQuadStack(v.view(), bo, &st).value();
        tQs.push_back(seconds(t0));
        st.peakMemoryBytes = qs::bench::peakRssBytes();
    }
    const double sbrS = median(tSbr), qsS = median(tQs);

    // Random point queries: the same seeded points; median over batches.
    std::mt19937_64 rng(42);
    const size_t batch = 100000, batches = std::max<size_t>(1, o.queries / batch);
    std::vector<uint32_t> pts(batch * 3);
    std::vector<double> nsRandom, nsCoherent;
    uint64_t checksum = 0;
    for (size_t b = 0; b < batches; ++b) {
        for (size_t i = 0; i < batch; ++i) {
            pts[3 * i] = uint32_t(rng() % d.w), pts[3 * i + 1] = uint32_t(rng() % d.h), pts[3 * i + 2] = uint32_t(rng() % d.d);
        }
        auto t0 = Clock::now();
        for (size_t i = 0; i < batch; ++i) checksum += q.sampleUnchecked(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
        nsRandom.push_back(seconds(t0) * 1e9 / double(batch));
        // Coherent: a run of consecutive voxels along x from a random start.
        const uint32_t y = uint32_t(rng() % d.h), z = uint32_t(rng() % d.d);
        t0 = Clock::now();
        size_t n = 0;
        for (uint32_t x = 0; n < batch; ++n, x = x + 1 == d.w ? 0 : x + 1) checksum += q.sampleUnchecked(x, y, z);
        nsCoherent.push_back(seconds(t0) * 1e9 / double(batch));
    }
    // Column queries: every column once.
    std::vector<qs::ColumnRun> runs;
    auto t0 = Clock::now();
    for (uint32_t y = 0; y < d.h; ++y)
        for (uint32_t x = 0; x < d.w; ++x) {
            q.columnRange(x, y, 0, d.d, runs);
            checksum += runs.size();
        }
    const double colS = seconds(t0);

    std::printf("\n%s: %ux%ux%u %s (%.1f M voxels), %u threads, medians of %d builds, %zu queries (checksum %llu)\n",
                gp.family.c_str(), d.w, d.h, d.d, std::string(qs::attrTypeName(v.type())).c_str(), voxels / 1e6,
                st.threads, o.reps, batches * batch, (unsigned long long)checksum);
    const double dense = double(v.byteSize());
    std::printf("  %-26s %12s %9s %10s\n", "size", "bytes", "bpv", "vs dense");
    std::printf("  %-26s %12.0f %9.4f %9.1fx\n", "dense grid", dense, dense * 8 / voxels, 1.0);
    std::printf("  %-26s %12llu %9.4f %9.1fx\n", "SBR (compact)", (unsigned long long)sbrBytes, sbrBytes * 8 / voxels,
                dense / double(sbrBytes));
    std::printf("  %-26s %12llu %9.4f %9.1fx  (%llu nodes, %llu intervals, %llu heightfields)\n",
                "QuadStack (in memory)", (unsigned long long)st.totalBytes, st.totalBytes * 8 / voxels,
                dense / double(st.totalBytes), (unsigned long long)st.nodes, (unsigned long long)st.intervals,
                (unsigned long long)st.heightfields);
    std::printf("  build: SBR %.1f ms (%.0f M voxels/s); QuadStack %.1f ms (%.0f M voxels/s) = %.2fx the SBR; "
                "peak RSS %.0f MB\n",
                sbrS * 1e3, voxels / sbrS / 1e6, qsS * 1e3, voxels / qsS / 1e6, qsS / sbrS, st.peakMemoryBytes / 1e6);
    std::printf("  point query: random %.1f ns, coherent %.1f ns (median ns per query)\n", median(nsRandom),
                median(nsCoherent));
    std::printf("  column query: %.1f M voxels/s (%.0f ns per column)\n", voxels / colS / 1e6,
                colS * 1e9 / double(d.columns()));
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "qs_bench_core: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--reps") o.reps = std::max(1, std::atoi(next()));
        else if (a == "--queries") o.queries = size_t(std::atoll(next()));
        else if (a == "--threads") o.threads = unsigned(std::atoi(next()));
        else if (a == "--help" || a == "-h") {
            std::printf("usage: qs_bench_core [--reps N] [--queries N] [--threads N] [FAMILY[:SCALE] ...]\n");
            return 0;
        } else o.datasets.push_back(a);
    }
    if (o.datasets.empty()) o.datasets = {"strata", "terrain2"};
    for (const auto& ds : o.datasets) runDataset(ds, o);
    return 0;
}
