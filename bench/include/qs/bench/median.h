// The median of timing samples, as every QuadStack benchmark and timing report takes it.
// Header-only (standard library only): the CLI, the test tools and python/bench use it
// beside the benchmark suite.
#pragma once

#include <algorithm>
#include <vector>

namespace qs::bench {

// The middle value (the mean of the two middle values for an even count); 0 when empty.
inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace qs::bench
