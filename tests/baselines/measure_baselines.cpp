// Measures every representation on one seeded layered volume (tests/test_support.h):
// bits per voxel in memory and on disk, build time (median of --reps builds) and random
// point-query time (the same --queries voxels for all, timed in batches of 1000; the
// median batch, per query). Prints a table; checks every answer against the volume.
//
//   qs_measure_baselines --dims 256 256 128 --layers 10 [--seed 1] [--reps 5]
//                        [--queries 1000000] [--only octree,sbr] [--csv] [--write OUT.raw]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>

#include "qs/bench/median.h"
#include "qs/convert/raw.h"
#include "qs/convert/representation.h"
#include "test_support.h"

namespace {

using Clock = std::chrono::steady_clock;

using qs::bench::median;

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Measure the baseline representations on a seeded layered volume"};
    std::vector<uint32_t> dims{256, 256, 128};
    uint32_t layers = 10, reps = 5, queries = 1000000;
    uint64_t seed = 1;
    std::string only, write;
    bool csv = false;
    app.add_option("--dims", dims, "W H D")->expected(3);
    app.add_option("--layers", layers, "Layers of the generated volume");
    app.add_option("--seed", seed, "Generator seed");
    app.add_option("--reps", reps, "Builds per representation (the median is reported)");
    app.add_option("--queries", queries, "Random point queries per representation");
    app.add_option("--only", only, "Comma-separated representation names (default: all)");
    app.add_flag("--csv", csv, "Print CSV instead of a table");
    app.add_option("--write", write, "Also write the volume as raw + sidecar (for qs convert -v, qs info)");
    CLI11_PARSE(app, argc, argv);

    qs::test::LayeredParams p;
    p.dims = {dims[0], dims[1], dims[2]};
    p.layers = layers;
    p.seed = seed;
    const qs::Volume v = qs::test::makeLayered(p);
    const qs::Dims d = v.dims();
    if (!write.empty()) {
        qs::convert::RawSidecar sc;
        sc.desc = v.desc();
        qs::Status st = qs::convert::writeRaw(write, v.view());
        if (st) st = qs::convert::writeSidecar(write + ".json", sc);
        if (!st) {
            std::fprintf(stderr, "%s\n", st.toString().c_str());
            return 2;
        }
    }
    const double voxels = double(d.voxels());

    // The same random voxels for every representation, and the answers they must give.
    std::mt19937_64 rng(12345);
    std::vector<uint32_t> xs(queries), ys(queries), zs(queries);
    uint64_t expectedSum = 0;
    for (uint32_t i = 0; i < queries; ++i) {
        xs[i] = uint32_t(rng() % d.w), ys[i] = uint32_t(rng() % d.h), zs[i] = uint32_t(rng() % d.d);
        expectedSum += v.at(xs[i], ys[i], zs[i]);
    }

    std::vector<std::string> names;
    if (only.empty()) {
        for (std::string_view n : qs::convert::representationNames()) names.emplace_back(n);
    } else {
        std::stringstream ss(only);
        for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
    }
    if (csv)
        std::printf("volume,representation,bpv_memory,bpv_file,build_s_median,query_ns_median\n");
    else
        std::printf("volume %ux%ux%u u8, %u layers, seed %llu; %u builds, %u random queries\n%-10s %12s %12s %12s %12s\n",
                    d.w, d.h, d.d, layers, (unsigned long long)seed, reps, queries, "repr", "bpv memory", "bpv file",
                    "build s", "query ns");
    int failures = 0;
    for (const std::string& name : names) {
        std::vector<double> builds;
        std::unique_ptr<qs::convert::Representation> rep;
        for (uint32_t r = 0; r < std::max(1u, reps); ++r) {
            rep.reset();
            auto made = qs::convert::makeRepresentation(name);
            if (!made) {
                std::fprintf(stderr, "%s\n", made.status().toString().c_str());
                return 2;
            }
            rep = std::move(*made);
            if (qs::Status s = rep->build(v.view()); !s) {
                std::fprintf(stderr, "%s: %s\n", name.c_str(), s.toString().c_str());
                return 1;
            }
            builds.push_back(rep->buildSeconds());
        }
        const uint64_t mem = rep->memoryBytes();
        const uint64_t file = rep->fileBytes().value();
        double queryNs = -1;
        if (rep->supportsRandomAccess()) {
            constexpr uint32_t kBatch = 1000;
            std::vector<double> batches;
            uint64_t sum = 0;
            for (uint32_t b = 0; b + kBatch <= queries; b += kBatch) {
                const auto t0 = Clock::now();
                for (uint32_t i = b; i < b + kBatch; ++i) sum += rep->sampleUnchecked(xs[i], ys[i], zs[i]);
                batches.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kBatch);
            }
            for (uint32_t i = queries / kBatch * kBatch; i < queries; ++i) sum += rep->sampleUnchecked(xs[i], ys[i], zs[i]);
            if (sum != expectedSum) {
                std::fprintf(stderr, "%s: point queries disagree with the volume\n", name.c_str());
                ++failures;
            }
            queryNs = median(batches);
        }
        const double bm = double(mem) * 8 / voxels, bf = double(file) * 8 / voxels;
        if (csv)
            std::printf("%ux%ux%u,%s,%.4f,%.4f,%.4f,%.1f\n", d.w, d.h, d.d, name.c_str(), bm, bf, median(builds), queryNs);
        else if (queryNs < 0)
            std::printf("%-10s %12.4f %12.4f %12.4f %12s\n", name.c_str(), bm, bf, median(builds), "-");
        else
            std::printf("%-10s %12.4f %12.4f %12.4f %12.1f\n", name.c_str(), bm, bf, median(builds), queryNs);
        std::fflush(stdout);
    }
    return failures ? 1 : 0;
}
