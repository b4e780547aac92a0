// qs_format_bench: the measurements of the file format (never run by the tests).
//
//   qs_format_bench big FILE [W H D LAYERS LEAF]
//       writes a large layered file directly from arrays: a quadtree whose leaves are
//       LEAF x LEAF columns (LEAF = W: the root only), each leaf holding LAYERS intervals
//       whose tops are raw16 heightfields (default 2048 2048 256 128 2048: about 1 GB)
//   qs_format_bench layered FILE W H D LAYERS SEED
//       builds a seeded layered volume (volumes.h) with the default build options and
//       writes it, for the per-section size breakdown (`qs info FILE`)
//   qs_format_bench load FILE [RUNS]
//       times qs::readFile with and without section checksums (median of RUNS, default 5,
//       after one warm-up read) and prints them with the file size
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "qs/qs.h"
#include "volumes.h"

namespace {

using namespace qs;

template <typename T>
T orDie(Expected<T> e, const char* what) {
    if (!e) {
        std::cerr << what << ": " << e.status().toString() << "\n";
        std::exit(1);
    }
    return std::move(e).value();
}

// Height of top k at column (x, y): 2k or 2k + 1, from a hash, so that tops are
// non-decreasing, no two layers merge, and every heightfield needs raw storage.
uint32_t topAt(uint32_t k, uint32_t x, uint32_t y) {
    uint64_t h = (uint64_t(x) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(y) * 0xC2B2AE3D27D4EB4Full) ^ (uint64_t(k) << 40);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return 2 * k + uint32_t(h & 1);
}

int writeBig(const std::string& path, uint32_t w, uint32_t h, uint32_t d, uint32_t layers, uint32_t leaf) {
    if (d < 2 * layers) {
        std::cerr << "need D >= 2 x LAYERS\n";
        return 2;
    }
    // Breadth-first tree down to rectangles of at most leaf x leaf columns.
    std::vector<layout::Rect> rects{{0, 0, w, h}};
    std::vector<uint32_t> depths{0};
    std::vector<layout::Node> nodes;
    std::vector<layout::Interval> intervals;
    std::vector<layout::HeightfieldRecord> records;
    std::vector<uint8_t> data;
    const std::vector<uint32_t> palette = {1, 2, 3, 4, 5, 6, 7};
    HfEncodeOptions raw;
    raw.codec = CodecChoice::kRaw;
    std::vector<uint32_t> heights;
    // encodeHeightfield reserves exactly what it appends: reserve the total once here.
    data.reserve(size_t(uint64_t(w) * h * 2 * (layers - 1) + (uint64_t(w) * h / (uint64_t(leaf) * leaf) + 1) * 4 * layers));
    for (size_t i = 0; i < rects.size(); ++i) {
        const layout::Rect r = rects[i];
        const uint32_t depth = depths[i];
        layout::Node n{0, uint32_t(intervals.size())};
        if (r.w > leaf || r.h > leaf) {
            n.firstChild = uint32_t(rects.size());
            for (uint32_t c = 0; c < layout::childCount(r); ++c) {
                rects.push_back(layout::childRect(r, c));
                depths.push_back(depth + 1);
            }
        } else {
            for (uint32_t k = 0; k < layers; ++k) {
                const uint32_t attr = k % uint32_t(palette.size());
                if (k + 1 == layers) {  // the last top is d everywhere
                    intervals.push_back({attr, layout::kInlineTop | d});
                    continue;
                }
                heights.resize(size_t(r.area()));
                for (uint32_t y = 0; y < r.h; ++y)
                    for (uint32_t x = 0; x < r.w; ++x) heights[size_t(y) * r.w + x] = topAt(k, r.x0 + x, r.y0 + y);
                layout::HeightfieldRecord rec;
                Status s = encodeHeightfield(heights, r.w, r.h, raw, rec, data);
                if (!s) {
                    std::cerr << s.toString() << "\n";
                    return 1;
                }
                rec.depth = uint8_t(depth);
                intervals.push_back({attr, uint32_t(records.size())});
                records.push_back(rec);
            }
        }
        nodes.push_back(n);
    }
    nodes.push_back({0, uint32_t(intervals.size())});
    records.push_back({0, 0, 0, 0, 0, data.size()});
    const VolumeDesc desc{{w, h, d}, AttrType::kU8, std::nullopt};
    QuadStack q = QuadStack::fromArrays(desc, std::move(nodes), std::move(intervals), std::move(records),
                                        std::move(data), palette);
    Status st = validateStructure(q);
    if (!st) {
        std::cerr << st.toString() << "\n";
        return 1;
    }
    st = writeFile(q, path);
    if (!st) {
        std::cerr << st.toString() << "\n";
        return 1;
    }
    std::cout << "wrote " << path << ": " << w << "x" << h << "x" << d << ", " << q.nodeCount() << " nodes, "
              << q.heightfieldCount() << " heightfields\n";
    return 0;
}

int writeLayered(const std::string& path, uint32_t w, uint32_t h, uint32_t d, uint32_t layers, uint64_t seed) {
    const Volume v = vectors::layered({{w, h, d}, AttrType::kU8, layers, seed, true, true});
    BuildStats stats;
    QuadStack q = orDie(buildQuadStack(v.view(), {}, &stats), "build");
    const Status st = writeFile(q, path);
    if (!st) {
        std::cerr << st.toString() << "\n";
        return 1;
    }
    std::cout << "wrote " << path << ": " << stats.nodes << " nodes, " << stats.intervals << " intervals, "
              << stats.heightfields << " heightfields, " << stats.bitsPerVoxel() << " bpv (core sections)\n";
    return 0;
}

double medianSeconds(int runs, const std::function<void()>& f) {
    std::vector<double> t;
    for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

int timeLoad(const std::string& path, int runs) {
    FileInfo info;
    ReadOptions on, off;
    off.verifyChecksums = false;
    orDie(readFile(path, on, &info), "read");  // warm-up: the file is in the page cache
    const double withSums = medianSeconds(runs, [&] { orDie(readFile(path, on), "read"); });
    const double without = medianSeconds(runs, [&] { orDie(readFile(path, off), "read"); });
    std::printf("file %s: %.3f GB\n", path.c_str(), double(info.fileSize) / 1e9);
    std::printf("readFile, checksums verified: %.4f s (median of %d, %.2f GB/s)\n", withSums, runs,
                double(info.fileSize) / 1e9 / withSums);
    std::printf("readFile, checksums skipped:  %.6f s (median of %d)\n", without, runs);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> a(argv + 1, argv + argc);
    auto num = [&](size_t i, uint64_t dflt) { return i < a.size() ? std::stoull(a[i]) : dflt; };
    if (a.size() >= 2 && a[0] == "big")
        return writeBig(a[1], uint32_t(num(2, 2048)), uint32_t(num(3, 2048)), uint32_t(num(4, 256)),
                        uint32_t(num(5, 128)), uint32_t(num(6, 2048)));
    if (a.size() == 7 && a[0] == "layered")
        return writeLayered(a[1], uint32_t(num(2, 0)), uint32_t(num(3, 0)), uint32_t(num(4, 0)), uint32_t(num(5, 0)),
                            num(6, 0));
    if (a.size() >= 2 && a[0] == "load") return timeLoad(a[1], int(num(2, 5)));
    std::cerr << "usage: qs_format_bench big FILE [W H D LAYERS LEAF] | layered FILE W H D LAYERS SEED |"
                 " load FILE [RUNS]\n";
    return 2;
}
