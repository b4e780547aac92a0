// libFuzzer target for the .qs reader (format-spec/quadstack-format.md §11, §16). Any
// input is either rejected with a Status or loads into a QuadStack on which every query
// is memory-safe; a file that loads survives serialize -> read with checksums on and
// decodes the same (a file of several variables: every variable). Section checksums are off, and the custom mutator (fuzz_common.h)
// repairs File_Size and the header checksum of most mutants.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include "fuzz_common.h"
#include "qs/qs.h"

namespace {

// Whole-volume work only on small volumes, so that the fuzzer runs hundreds of inputs a second.
constexpr uint64_t kSmallColumns = 1u << 12;
constexpr uint64_t kSmallVoxels = 1u << 16;

void exercise(const qs::QuadStack& q) {
    const qs::Dims& d = q.dims();
    std::vector<qs::ColumnRun> runs;
    for (uint32_t y = 0; y < d.h && y < 16; ++y)
        for (uint32_t x = 0; x < d.w && x < 16; ++x) {
            (void)q.column(x, y, runs);
            (void)q.sample(x, y, d.d - 1 - (x + y) % d.d);
        }
    (void)q.sample(d.w - 1, d.h - 1, 0);
    if (d.columns() <= kSmallColumns) {
        (void)qs::validateInvariant(q, 1);
        // A MIPS section that passed the load checks: every texel read and checked.
        if (!q.sections().mipmaps.empty()) (void)qs::verifyMipmaps(q);
    }
    (void)qs::summarize(q);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    qs::ReadOptions ro;
    ro.verifyChecksums = false;
    ro.maxColumns = 1u << 20;  // bounded work per input
    ro.maxDepth = 1u << 16;
    qs::FileInfo info;
    auto q = qs::readMemory(std::span<const uint8_t>(data, size), ro, &info);
    if (!q) return 0;
    exercise(*q);
    if (!info.variables.empty()) {
        // A file of several variables (VARS): every variable loads and is queried, and the
        // dataset survives serialize -> read with checksums on.
        auto ds = qs::readDatasetMemory(std::span<const uint8_t>(data, size), ro);
        if (!ds || ds->variables.size() != info.variables.size()) __builtin_trap();
        for (const qs::Variable& v : ds->variables) exercise(v.data);
        auto dsBytes = qs::serialize(*ds);
        if (!dsBytes || !qs::readDatasetMemory(*dsBytes)) __builtin_trap();
    }
    std::optional<qs::Volume> volume;
    if (q->dims().voxels() <= kSmallVoxels) {
        auto v = q->decode(1);
        if (!v) __builtin_trap();
        volume = std::move(*v);
    }
    auto bytes = qs::serialize(*q);
    if (!bytes) __builtin_trap();
    auto again = qs::readMemory(*bytes);
    if (!again) __builtin_trap();
    if (volume && !(again->decode(1).value() == *volume)) __builtin_trap();
    return 0;
}
