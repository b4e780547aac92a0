// Peak resident set of this process (Linux /proc), for the figures the qs CLI, the
// Python bindings and the benchmarks report beside a build. Header-only: it needs no
// more than the standard library. The library (libqs) never touches process state.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace qs::bench {

// Resets the process's high-water mark (VmHWM) to its current resident set: writing 5 to
// /proc/self/clear_refs. Without it (or where the kernel refuses) the peak below is
// the process's since its start.
inline void resetPeakRss() {
    std::ofstream f("/proc/self/clear_refs");
    if (f) f << "5";
}

// VmHWM of /proc/self/status in bytes; 0 where it cannot be read.
inline uint64_t peakRssBytes() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
    return 0;
}

}  // namespace qs::bench
