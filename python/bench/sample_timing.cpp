// qs_sample_timing FILE.qs POINTS.i64 [REPEATS]: the C++ side of python/bench/bench.py.
//
// Times QuadStack::sampleUnchecked over the same batch of points that the Python
// benchmark passes to QuadStack.sample (POINTS.i64: N × 3 little-endian int64 (x, y, z),
// all inside the volume), once on one thread and once spread over all cores the way the
// binding spreads them (chunks of 16384 points, qs::detail::parallelFor). Prints the
// median over REPEATS runs (default 7) as ns per point and points per second, and a
// checksum of the values so the loop cannot be optimised away.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <vector>

#include "qs/bench/median.h"
#include "qs/detail/parallel.h"
#include "qs/io.h"

using qs::bench::median;

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: qs_sample_timing FILE.qs POINTS.i64 [REPEATS]\n");
        return 2;
    }
    auto q = qs::readFile(argv[1]);
    if (!q) {
        std::fprintf(stderr, "qs_sample_timing: %s\n", q.status().toString().c_str());
        return 2;
    }
    std::ifstream in(argv[2], std::ios::binary | std::ios::ate);
    const auto bytes = static_cast<size_t>(in.tellg());
    std::vector<int64_t> pts(bytes / sizeof(int64_t));
    in.seekg(0);
    in.read(reinterpret_cast<char*>(pts.data()), std::streamsize(pts.size() * sizeof(int64_t)));
    const size_t n = pts.size() / 3;
    const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 7;
    std::vector<uint32_t> out(n);
    uint64_t checksum = 0;
    for (unsigned threads : {1u, 0u}) {
        std::vector<double> secs;
        for (int r = 0; r < repeats; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            constexpr uint64_t kChunk = uint64_t(1) << 14;
            qs::detail::parallelFor((n + kChunk - 1) / kChunk, threads, [&](uint64_t c) {
                for (uint64_t i = c * kChunk, e = std::min<uint64_t>(n, (c + 1) * kChunk); i < e; ++i)
                    out[i] = q->sampleUnchecked(uint32_t(pts[3 * i]), uint32_t(pts[3 * i + 1]), uint32_t(pts[3 * i + 2]));
            });
            secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            for (uint32_t v : out) checksum += v;
        }
        const double s = median(secs);
        std::printf("cpp threads=%u points=%zu median_s=%.6f ns_per_point=%.2f points_per_s=%.4g\n",
                    qs::detail::resolveThreads(threads), n, s, s * 1e9 / double(n), double(n) / s);
    }
    std::printf("checksum=%llu\n", static_cast<unsigned long long>(checksum));
    return 0;
}
