// Shared by the libFuzzer targets: a custom mutator that repairs File_Size and the header
// checksum of most mutants (which a reader always verifies), so that mutations reach the
// directory and structural checks instead of stopping there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "qs/io.h"

namespace qs::fuzz {

inline void put64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }  // little-endian hosts only (bytes.h)

// Rewrites File_Size and Header_Checksum (spec §4, §14) to match the bytes.
inline void repairHeader(uint8_t* data, size_t size, bool fileSize) {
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

}  // namespace qs::fuzz

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t maxSize);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t maxSize, unsigned int seed) {
    size = LLVMFuzzerMutate(data, size, maxSize);
    if (seed % 8 != 0) qs::fuzz::repairHeader(data, size, seed % 8 != 1);  // some mutants stay unrepaired
    return size;
}
