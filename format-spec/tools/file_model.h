// A .qs file as its parts (format-spec/quadstack-format.md §3–§5): the 64-byte header
// and a list of sections. The vector tool edits these parts to craft files with one
// chosen defect and emits them with the canonical layout and fresh checksums, so the
// defect is the only thing wrong with the file.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "qs/io.h"

namespace qs::vectors {

using Bytes = std::vector<uint8_t>;

// Little-endian access to a byte buffer (the format is little-endian, §2).
inline uint32_t rd32(const Bytes& b, size_t off) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = v << 8 | b.at(off + size_t(i));
    return v;
}
inline uint64_t rd64(const Bytes& b, size_t off) { return rd32(b, off) | uint64_t(rd32(b, off + 4)) << 32; }
inline void wr16(Bytes& b, size_t off, uint16_t v) {
    for (int i = 0; i < 2; ++i) b.at(off + size_t(i)) = uint8_t(v >> (8 * i));
}
inline void wr32(Bytes& b, size_t off, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.at(off + size_t(i)) = uint8_t(v >> (8 * i));
}
inline void wr64(Bytes& b, size_t off, uint64_t v) {
    wr32(b, off, uint32_t(v));
    wr32(b, off + 4, uint32_t(v >> 32));
}
inline void append32(Bytes& b, uint32_t v) {
    b.resize(b.size() + 4);
    wr32(b, b.size() - 4, v);
}

// Header field offsets (§4).
enum HeaderOffset : size_t {
    kOffVersionMajor = 8,
    kOffVersionMinor = 10,
    kOffHeaderFlags = 12,
    kOffWidth = 16,
    kOffHeight = 20,
    kOffDepth = 24,
    kOffAttributeType = 28,
    kOffNodata = 32,
    kOffSectionCount = 36,
    kOffDirectoryOffset = 40,
    kOffFileSize = 48,
    kOffHeaderChecksum = 56,
};

struct Section {
    uint32_t id = 0;
    uint32_t flags = 0;
    Bytes bytes;
};

struct FileModel {
    Bytes header;  // 64 bytes; Section_Count, File_Size and Header_Checksum are rewritten by emit()
    std::vector<Section> sections;

    Section& get(uint32_t id) {
        for (Section& s : sections)
            if (s.id == id) return s;
        throw std::runtime_error("no section " + sectionName(id));
    }
};

inline uint64_t align64(uint64_t v) { return (v + 63) / 64 * 64; }

// Splits a valid file into its parts.
inline FileModel parseModel(const Bytes& file) {
    FileModel m;
    m.header.assign(file.begin(), file.begin() + kHeaderSize);
    const uint32_t count = rd32(file, kOffSectionCount);
    for (uint32_t i = 0; i < count; ++i) {
        const size_t e = kHeaderSize + size_t(kDirectoryEntrySize) * i;
        Section s;
        s.id = rd32(file, e);
        s.flags = rd32(file, e + 4);
        const uint64_t off = rd64(file, e + 8), size = rd64(file, e + 16);
        s.bytes.assign(file.begin() + ptrdiff_t(off), file.begin() + ptrdiff_t(off + size));
        m.sections.push_back(std::move(s));
    }
    return m;
}

// Recomputes Header_Checksum over header bytes [0, 56) and the directory.
inline void rehashHeader(Bytes& file) {
    const uint64_t dirEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * rd32(file, kOffSectionCount);
    Bytes covered(file.begin(), file.begin() + 56);
    covered.insert(covered.end(), file.begin() + kHeaderSize, file.begin() + ptrdiff_t(dirEnd));
    wr64(file, kOffHeaderChecksum, checksum64(covered));
}

// The file with the canonical layout (§5: each section at the first 64-aligned offset
// after the previous one, zero padding) and every checksum recomputed.
inline Bytes emit(const FileModel& m) {
    Bytes out = m.header;
    const uint64_t dirEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * m.sections.size();
    out.resize(size_t(dirEnd), 0);
    uint64_t end = dirEnd;
    for (size_t i = 0; i < m.sections.size(); ++i) {
        const Section& s = m.sections[i];
        const uint64_t off = align64(end);
        const size_t e = kHeaderSize + size_t(kDirectoryEntrySize) * i;
        wr32(out, e, s.id);
        wr32(out, e + 4, s.flags);
        wr64(out, e + 8, off);
        wr64(out, e + 16, s.bytes.size());
        wr64(out, e + 24, checksum64(s.bytes));
        out.resize(size_t(off), 0);
        out.insert(out.end(), s.bytes.begin(), s.bytes.end());
        end = off + s.bytes.size();
    }
    wr32(out, kOffSectionCount, uint32_t(m.sections.size()));
    wr64(out, kOffFileSize, out.size());
    rehashHeader(out);
    return out;
}

}  // namespace qs::vectors
