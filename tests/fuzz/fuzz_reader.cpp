// libFuzzer target for the .qs reader (format-spec/quadstack-format.md §11, §16). Any
// input is either rejected with a Status or loads into a QuadStack on which every query
// is memory-safe; a file that loads survives serialize -> read with checksums on and
// decodes the same. Section checksums are off, and the custom mutator below repairs
// File_Size and the header checksum of most mutants (which a reader always verifies), so
// that mutations reach the directory and structural checks instead of stopping there.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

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

void put64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }  // little-endian hosts only (bytes.h)

// Rewrites File_Size and Header_Checksum (spec §4, §14) to match the bytes.
void repairHeader(uint8_t* data, size_t size, bool fileSize) {
    if (size < qs::kHeaderSize) return;
    uint32_t count;
    std::memcpy(&count, data + 36, 4);
    const uint64_t dirEnd = qs::kHeaderSize + uint64_t(qs::kDirectoryEntrySize) * count;
    if (count > 1024 || dirEnd > size) return;
    if (fileSize) put64(data + 48, size);
    std::vector<uint8_t> covered(data, data + 56);
    covered.insert(covered.end(), data + qs::kHeaderSize, data + dirEnd);
    put64(data + 56, qs::checksum64(covered));
}

}  // namespace

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned int seed) {
    size = LLVMFuzzerMutate(data, size, maxSize);
    if (seed % 8 != 0) repairHeader(data, size, seed % 8 != 1);  // some mutants stay unrepaired
    return size;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    qs::ReadOptions ro;
    ro.verifyChecksums = false;
    ro.maxColumns = 1u << 20;  // bounded work per input
    ro.maxDepth = 1u << 16;
    auto q = qs::readMemory(std::span<const uint8_t>(data, size), ro);
    if (!q) return 0;
    exercise(*q);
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
