// QuadStack benchmark suite — the machine and build line of every result file.
#include <lzma.h>
#include <oneapi/tbb/version.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include "qs/bench/harness.h"
#include "qs/gen/generate.h"
#include "qs/version.h"

#ifndef QS_BENCH_SOURCE_DIR
#define QS_BENCH_SOURCE_DIR ""
#endif
#ifndef QS_BENCH_BUILD_TYPE
#define QS_BENCH_BUILD_TYPE "unknown"
#endif
#ifndef QS_BENCH_CXX_FLAGS
#define QS_BENCH_CXX_FLAGS "unknown"
#endif
#ifndef QS_BENCH_OPENVDB_VERSION
#define QS_BENCH_OPENVDB_VERSION "unknown"
#endif

namespace qs::bench {

namespace {

std::string trim(std::string s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    const auto e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// First line of a command's standard output ("" when it fails).
std::string commandLine(const std::string& cmd) {
    std::string out;
    if (FILE* p = ::popen((cmd + " 2>/dev/null").c_str(), "r")) {
        std::array<char, 256> buf{};
        if (std::fgets(buf.data(), int(buf.size()), p)) out = buf.data();
        ::pclose(p);
    }
    return trim(out);
}

std::string procField(const char* path, const std::string& key) {
    std::ifstream f(path);
    for (std::string line; std::getline(f, line);)
        if (line.compare(0, key.size(), key) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return trim(line.substr(colon + 1));
        }
    return "";
}

std::string compilerText() {
#if defined(__clang__)
    return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
    return std::string("g++ ") + __VERSION__;
#else
    return "unknown";
#endif
}

}  // namespace

MachineInfo machineInfo() {
    MachineInfo m;
    m.cpu = procField("/proc/cpuinfo", "model name");
    if (m.cpu.empty()) m.cpu = "unknown";
    m.cores = std::thread::hardware_concurrency();
    const std::string mem = procField("/proc/meminfo", "MemTotal");  // "23456789 kB"
    m.memoryBytes = mem.empty() ? 0 : std::stoull(mem) * 1024;
    m.compiler = compilerText();
    m.buildType = QS_BENCH_BUILD_TYPE;
    m.buildFlags = trim(QS_BENCH_CXX_FLAGS);
    m.libraries = std::string("libqs ") + kVersionString + ", " + gen::kGeneratorVersion + ", zstd " +
                  ZSTD_versionString() + ", liblzma " + lzma_version_string() + ", OpenVDB " +
                  QS_BENCH_OPENVDB_VERSION + ", oneTBB " + TBB_VERSION_STRING;
    const std::string src = QS_BENCH_SOURCE_DIR;
    if (!src.empty()) {
        m.gitCommit = commandLine("git -C '" + src + "' rev-parse --short=12 HEAD");
        if (!m.gitCommit.empty() &&
            !commandLine("git -C '" + src + "' status --porcelain --untracked-files=no").empty())
            m.gitCommit += "-dirty";
    }
    if (m.gitCommit.empty()) m.gitCommit = "unknown";
    const std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    m.date = date;
    {
        std::ifstream f("/proc/loadavg");
        std::string a, b, c;
        if (f >> a >> b >> c) m.loadAverage = a + " " + b + " " + c;
    }
    struct utsname u {};
    m.os = ::uname(&u) == 0 ? std::string(u.sysname) + " " + u.release + " " + u.machine : "unknown";
    return m;
}

double loadAverage1() {
    std::ifstream f("/proc/loadavg");
    double a = -1;
    if (!(f >> a)) return -1;
    return a;
}

CpuTimes cpuTimes() {
    CpuTimes t;
    t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    {
        std::ifstream f("/proc/stat");
        std::string cpu;
        double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
        if (f >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal && cpu == "cpu") {
            const long hz = ::sysconf(_SC_CLK_TCK);
            if (hz > 0) t.machine = (user + nice + system + irq + softirq + steal) / double(hz);
        }
    }
    auto seconds = [](const timeval& v) { return double(v.tv_sec) + double(v.tv_usec) * 1e-6; };
    rusage self {}, children {};
    if (::getrusage(RUSAGE_SELF, &self) == 0) t.own += seconds(self.ru_utime) + seconds(self.ru_stime);
    if (::getrusage(RUSAGE_CHILDREN, &children) == 0)
        t.own += seconds(children.ru_utime) + seconds(children.ru_stime);
    return t;
}

double otherCores(const CpuTimes& a, const CpuTimes& b) {
    if (a.machine < 0 || b.machine < 0 || !(b.wall > a.wall)) return -1;
    // /proc/stat counts in clock ticks (10 ms) and getrusage in microseconds: the
    // difference is clamped at 0 rather than reported as negative work.
    return std::max(0.0, ((b.machine - a.machine) - (b.own - a.own)) / (b.wall - a.wall));
}

bool isTimingUnit(const std::string& unit) {
    return unit == "s" || unit == "ms" || unit == "us" || unit == "ns" || unit == "Mvoxel/s" || unit == "Mrays/s";
}

std::string MachineInfo::line() const {
    char mem[32];
    std::snprintf(mem, sizeof mem, "%.1f GiB", double(memoryBytes) / double(1ull << 30));
    return cpu + ", " + std::to_string(cores) + " cores, " + mem + " RAM, " + os + "; " + compiler + ", " + buildType +
           " " + buildFlags + "; " + libraries + "; commit " + gitCommit + "; " + date + "; load average at start " +
           loadAverage;
}

}  // namespace qs::bench
