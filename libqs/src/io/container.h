// Internal to the .qs reader and writer (format-spec/quadstack-format.md): what the
// container code (container.cpp), the section codecs (sections.cpp) and the POSIX file
// layer (posix.cpp) share. Not installed.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "qs/io.h"

namespace qs::io_detail {

constexpr uint32_t kHeaderFlagNodata = 1u;
// Header_Flags and Section_Flags: bits 0..15 are defined or unused (a reader ignores an
// unused bit, so a minor version may give it a meaning old readers can skip); bits
// 16..31 are reserved and must be zero.
constexpr uint32_t kReservedFlagBits = 0xFFFF0000u;
constexpr uint32_t kMaxSections = 1024;

inline uint64_t align64(uint64_t v) { return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

// The section ids this version of the format defines.
bool isKnown(uint32_t id);

// One section on its way into a file.
struct PendingSection {
    uint32_t id;
    uint32_t flags;
    std::vector<uint8_t> bytes;
};

// --- section codecs (sections.cpp) ---------------------------------------------------

// The sections of q in file order: the required array sections, then MIPS, ATTR, GEOR,
// META and options.extraSections.
Expected<std::vector<PendingSection>> encodeSections(const QuadStack& q, const WriteOptions& options);

// allowTrailing: the file is of a newer minor version, which may append fields.
Status decodeAttributes(std::span<const uint8_t> bytes, uint64_t offset, AttrType type, bool allowTrailing,
                        AttributeTable& table);
Status decodeGeoref(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing, Georeference& g);

// --- container (container.cpp) -------------------------------------------------------

// The reading procedure of the spec's §11.1 over the bytes of a whole file; backing keeps
// them alive for the QuadStack's sections.
Expected<QuadStack> parse(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
                          std::shared_ptr<const void> backing);

}  // namespace qs::io_detail
