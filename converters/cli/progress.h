// qs command-line tool — progress on the terminal.
//
// Debian has no C++ progress bar library, so this is a small renderer in the manner of
// the usual terminal tools: one line on stderr, redrawn in place (carriage return and
// erase-to-end-of-line) at most ten times a second, with the label, percentage, a bar,
// the amount done, the rate and the time left; the last draw ends the line. It draws
// only when stderr is a terminal, unless --progress forces it (--no-progress turns it
// off). The library reports through qs::ProgressFn callbacks; only the tool prints.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "cli.h"
#include "qs/stream.h"

namespace qs::cli {

// -1: automatic (a terminal on stderr), 0: off, 1: on.
struct ProgressFlag {
    int mode = -1;
    bool enabled() const;
};

// Adds --progress / --no-progress to a command.
void addProgressFlags(CLI::App* cmd, ProgressFlag& flag);

class ProgressBar {
public:
    // `unit` names what is counted ("voxels", "tiles"); rates are shown with SI prefixes.
    ProgressBar(std::string label, std::string unit, bool enabled);
    ~ProgressBar();
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    void update(uint64_t done, uint64_t total);
    // Draws the final state and ends the line (once; the destructor calls it).
    void finish();
    // A callback for library code that reports into this bar.
    ProgressFn callback() {
        return [this](uint64_t d, uint64_t t) { update(d, t); };
    }
    bool enabled() const { return mEnabled; }

private:
    void draw(bool final);
    std::string mLabel, mUnit;
    bool mEnabled, mDrawn = false, mFinished = false;
    uint64_t mDone = 0, mTotal = 0;
    std::chrono::steady_clock::time_point mStart, mLastDraw;
};

// A SlabSource that reports the voxels read from `inner` to a bar.
class ProgressSlabSource final : public SlabSource {
public:
    ProgressSlabSource(SlabSource& inner, ProgressBar& bar) : mInner(inner), mBar(bar) {}
    const VolumeDesc& desc() const override { return mInner.desc(); }
    Status read(uint32_t z0, uint32_t nz, void* out) override {
        Status s = mInner.read(z0, nz, out);
        const Dims& d = mInner.desc().dims;
        mBar.update(uint64_t(z0 + nz) * d.columns(), d.voxels());
        return s;
    }

private:
    SlabSource& mInner;
    ProgressBar& mBar;
};

}  // namespace qs::cli
