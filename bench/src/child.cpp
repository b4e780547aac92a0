// QuadStack benchmark suite — child processes, the result lines they send, memory
// accounting and the shared query points (see harness.h for why children).
#include "child.h"

#include <fcntl.h>
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>

namespace qs::bench::detail {

namespace {

void writeAll(int fd, const std::string& s) {
    size_t done = 0;
    while (done < s.size()) {
        const ssize_t k = ::write(fd, s.data() + done, s.size() - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return;
        done += size_t(k);
    }
}

std::string oneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\t', ' ');
    return s;
}

}  // namespace

ChildResult runInChild(const std::function<Status(std::string& out)>& fn) {
    ChildResult r;
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
        r.failure = std::string("pipe: ") + std::strerror(errno);
        return r;
    }
    std::fflush(nullptr);  // nothing buffered may be written twice
    const pid_t pid = ::fork();
    if (pid < 0) {
        r.failure = std::string("fork: ") + std::strerror(errno);
        ::close(fds[0]);
        ::close(fds[1]);
        return r;
    }
    if (pid == 0) {
        ::close(fds[0]);
        std::string out;
        int code = 0;
        try {
            if (Status s = fn(out); !s) {
                out += "error\t" + oneLine(s.toString()) + "\n";
                code = 3;
            }
        } catch (const std::exception& e) {
            out += std::string("error\texception: ") + oneLine(e.what()) + "\n";
            code = 3;
        }
        writeAll(fds[1], out);
        std::fflush(nullptr);
        ::_exit(code);  // no destructors, no atexit handlers of the parent's state
    }
    ::close(fds[1]);
    char buf[4096];
    for (;;) {
        const ssize_t k = ::read(fds[0], buf, sizeof buf);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        r.output.append(buf, size_t(k));
    }
    ::close(fds[0]);
    int status = 0;
    struct rusage ru {};
    while (::wait4(pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }
    r.maxRssBytes = uint64_t(ru.ru_maxrss) * 1024;  // Linux reports kilobytes
    if (WIFEXITED(status)) {
        r.exitedOk = WEXITSTATUS(status) == 0;
        if (!r.exitedOk) r.failure = "exit status " + std::to_string(WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
        r.failure = "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    } else {
        r.failure = "ended with wait status " + std::to_string(status);
    }
    return r;
}

void appendRow(std::string& out, const std::string& metric, double value, const std::string& unit, uint32_t samples,
               std::optional<double> min, std::optional<double> max) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s\t%.17g\t%s\t%u\t", metric.c_str(), value, unit.c_str(), samples);
    out += buf;
    if (min) {
        std::snprintf(buf, sizeof buf, "%.17g", *min);
        out += buf;
    }
    out += '\t';
    if (max) {
        std::snprintf(buf, sizeof buf, "%.17g", *max);
        out += buf;
    }
    out += '\n';
}

void parseRows(const std::string& text, const std::string& dataset, const std::string& representation,
               std::vector<Row>& rows, std::vector<std::string>& errors) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> f;
        std::istringstream ls(line);
        for (std::string field; std::getline(ls, field, '\t');) f.push_back(field);
        if (line.back() == '\t') f.emplace_back();
        if (f.size() >= 2 && f[0] == "error") {
            errors.push_back(f[1]);
            continue;
        }
        if (f.size() != 6) {
            errors.push_back("malformed result line '" + line + "'");
            continue;
        }
        Row r;
        r.dataset = dataset;
        r.representation = representation;
        r.metric = f[0];
        r.value = std::strtod(f[1].c_str(), nullptr);
        r.unit = f[2];
        r.samples = uint32_t(std::strtoul(f[3].c_str(), nullptr, 10));
        if (!f[4].empty()) r.min = std::strtod(f[4].c_str(), nullptr);
        if (!f[5].empty()) r.max = std::strtod(f[5].c_str(), nullptr);
        rows.push_back(std::move(r));
    }
}

uint64_t startMemoryAccounting(bool& hwmReset) {
    ::malloc_trim(0);
    uint64_t pages = 0, resident = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        unsigned long long a = 0, b = 0;
        if (std::fscanf(f, "%llu %llu", &a, &b) == 2) pages = a, resident = b;
        std::fclose(f);
    }
    (void)pages;
    hwmReset = false;
    // "5" resets the peak resident set size to the current one (Linux >= 4.0).
    if (int fd = ::open("/proc/self/clear_refs", O_WRONLY | O_CLOEXEC); fd >= 0) {
        hwmReset = ::write(fd, "5", 1) == 1;
        ::close(fd);
    }
    return resident * uint64_t(::sysconf(_SC_PAGESIZE));
}

QuerySet makeQueries(const Dims& d, uint64_t points, uint32_t columns, uint64_t seed) {
    QuerySet q;
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 12345);
    auto below = [&](uint32_t n) { return uint32_t(rng() % n); };
    q.rx.resize(points), q.ry.resize(points), q.rz.resize(points);
    for (uint64_t i = 0; i < points; ++i) q.rx[i] = below(d.w), q.ry[i] = below(d.h), q.rz[i] = below(d.d);

    // Coherent: what a ray marcher asks for. Each walk starts at a random voxel and takes
    // unit steps along a random direction, reflecting at the volume's faces.
    auto reflect = [](double p, uint32_t n) {
        const double period = 2.0 * n;
        double m = std::fmod(p, period);
        if (m < 0) m += period;
        if (m >= n) m = period - m - 1e-9;
        return std::min(uint32_t(m), n - 1);
    };
    q.cx.resize(points), q.cy.resize(points), q.cz.resize(points);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (uint64_t i = 0; i < points;) {
        double dx, dy, dz, len2;
        do {
            dx = u(rng), dy = u(rng), dz = u(rng);
            len2 = dx * dx + dy * dy + dz * dz;
        } while (len2 > 1.0 || len2 < 1e-6);
        const double s = 1.0 / std::sqrt(len2);
        dx *= s, dy *= s, dz *= s;
        const double x0 = below(d.w) + 0.5, y0 = below(d.h) + 0.5, z0 = below(d.d) + 0.5;
        for (uint32_t k = 0; k < QuerySet::kWalk && i < points; ++k, ++i) {
            q.cx[i] = reflect(x0 + k * dx, d.w);
            q.cy[i] = reflect(y0 + k * dy, d.h);
            q.cz[i] = reflect(z0 + k * dz, d.d);
        }
    }
    q.colX.resize(columns), q.colY.resize(columns);
    for (uint32_t i = 0; i < columns; ++i) q.colX[i] = below(d.w), q.colY[i] = below(d.h);
    return q;
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::pair<std::string, int> capture(const std::string& cmd) {
    std::string out;
    FILE* p = ::popen(cmd.c_str(), "r");
    if (!p) return {"", -1};
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int st = ::pclose(p);
    return {out, WIFEXITED(st) ? WEXITSTATUS(st) : -1};
}

BatchTiming timeBatches(uint64_t n, uint64_t batch, const std::function<void(uint64_t, uint64_t)>& fn) {
    std::vector<double> perItem;
    perItem.reserve(size_t(n / batch + 1));
    for (uint64_t b = 0; b < n; b += batch) {
        const uint64_t e = std::min(n, b + batch);
        const auto t0 = Clock::now();
        fn(b, e);
        const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
        perItem.push_back(ns / double(e - b));
    }
    BatchTiming t;
    t.batches = uint32_t(perItem.size());
    if (!perItem.empty()) {
        t.min = *std::min_element(perItem.begin(), perItem.end());
        t.max = *std::max_element(perItem.begin(), perItem.end());
        t.median = median(std::move(perItem));
    }
    return t;
}

}  // namespace qs::bench::detail
