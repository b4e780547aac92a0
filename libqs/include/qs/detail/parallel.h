// QuadStack — minimal fork/join helpers over std::thread.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <vector>

namespace qs::detail {

// Number of worker threads to use: `requested` if non-zero, else the hardware count.
inline unsigned resolveThreads(unsigned requested) {
    if (requested) return requested;
    unsigned hw = std::thread::hardware_concurrency();
    return hw ? hw : 1;
}

// Calls fn(i) for every i in [0, n), distributing indices dynamically over `threads`
// workers (the caller's thread is one of them). fn must not throw.
template <typename Fn>
void parallelFor(uint64_t n, unsigned threads, Fn&& fn) {
    threads = unsigned(std::min<uint64_t>(resolveThreads(threads), n));
    if (threads <= 1) {
        for (uint64_t i = 0; i < n; ++i) fn(i);
        return;
    }
    std::atomic<uint64_t> next{0};
    auto worker = [&] {
        for (uint64_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;) fn(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
}

}  // namespace qs::detail
