#include "progress.h"

#include <cmath>
#include <cstdio>
#include <sys/ioctl.h>
#include <unistd.h>

namespace qs::cli {

bool ProgressFlag::enabled() const { return mode < 0 ? ::isatty(STDERR_FILENO) == 1 : mode == 1; }

void addProgressFlags(CLI::App* cmd, ProgressFlag& flag) {
    cmd->add_flag_function(
        "--progress", [&flag](int64_t) { flag.mode = 1; },
        "Show a progress bar on stderr even when it is not a terminal");
    cmd->add_flag_function(
        "--no-progress", [&flag](int64_t) { flag.mode = 0; }, "Never show a progress bar (default: only on a terminal)");
}

namespace {

using Clock = std::chrono::steady_clock;

std::string si(double v) {
    const char* prefixes[] = {"", "k", "M", "G", "T", "P"};
    int p = 0;
    while (std::fabs(v) >= 1000 && p < 5) v /= 1000, ++p;
    char buf[32];
    std::snprintf(buf, sizeof buf, v < 10 && p ? "%.2f%s" : v < 100 && p ? "%.1f%s" : "%.0f%s", v, prefixes[p]);
    return buf;
}

std::string clock(double s) {
    if (!std::isfinite(s) || s < 0) return "--:--";
    const long t = long(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%02ld:%02ld", t / 60, t % 60);
    return buf;
}

int terminalWidth() {
    winsize ws{};
    if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col >= 40) return ws.ws_col;
    return 80;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, std::string unit, bool enabled)
    : mLabel(std::move(label)), mUnit(std::move(unit)), mEnabled(enabled), mStart(Clock::now()), mLastDraw(mStart) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(uint64_t done, uint64_t total) {
    mDone = done;
    mTotal = total;
    if (!mEnabled || mFinished) return;
    const auto now = Clock::now();
    if (mDrawn && now - mLastDraw < std::chrono::milliseconds(100)) return;
    mLastDraw = now;
    draw(false);
}

void ProgressBar::finish() {
    if (mFinished) return;
    mFinished = true;
    if (!mEnabled || !mDrawn) return;
    draw(true);
    std::fputc('\n', stderr);
    std::fflush(stderr);
}

void ProgressBar::draw(bool final) {
    mDrawn = true;
    const double elapsed = std::chrono::duration<double>(Clock::now() - mStart).count();
    const double frac = mTotal ? std::min(1.0, double(mDone) / double(mTotal)) : 0.0;
    const double rate = elapsed > 0 ? double(mDone) / elapsed : 0.0;
    const double eta = final ? elapsed : rate > 0 ? double(mTotal - std::min(mDone, mTotal)) / rate : NAN;
    char pct[16];
    std::snprintf(pct, sizeof pct, "%3.0f%%", frac * 100);
    const std::string right = " " + si(double(mDone)) + " " + mUnit + " " + si(rate) + " " + mUnit + "/s " +
                              (final ? "in " : "ETA ") + clock(eta);
    const int width = terminalWidth() - 1;
    const int barWidth = std::max(10, width - int(mLabel.size() + 1 + 5 + 2 + right.size()));
    const int filled = int(frac * barWidth + 0.5);
    std::string line = mLabel + " " + pct + " [" + std::string(size_t(filled), '#') +
                       std::string(size_t(barWidth - filled), '.') + "]" + right;
    std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
    std::fflush(stderr);
}

}  // namespace qs::cli
