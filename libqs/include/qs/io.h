// QuadStack — the .qs file: reading (zero-copy from a mapping) and writing (atomic).
//
// The normative description is format-spec/quadstack-format.md (version 1.0). A file
// is a 64-byte header, a section directory (32 bytes per section) and 64-byte aligned
// sections. The required sections hold the arrays of layout.h verbatim, so a reader maps
// the file and queries run on the mapped bytes without any parse step.
//
//   | Magic + Header | Section_Directory | pad | section 0 | pad | section 1 | ...
//   |    64 bytes    |  32 bytes × n     |     |           |     |           |
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "qs/quadstack.h"
#include "qs/status.h"

namespace qs {

inline constexpr uint16_t kFormatMajor = 1;
inline constexpr uint16_t kFormatMinor = 0;
// The minor version of a file that uses a required feature of format 1.1 (spec §15.1);
// a file that uses none is written as 1.0 (kFormatMinor), byte for byte.
inline constexpr uint16_t kFormatMinorFeatures = 1;
inline constexpr uint8_t kMagic[8] = {0x89, 'Q', 'S', 'T', 'K', 0x0D, 0x0A, 0x1A};
inline constexpr uint32_t kHeaderSize = 64;
inline constexpr uint32_t kDirectoryEntrySize = 32;
inline constexpr uint32_t kSectionAlignment = 64;

// Section identifiers: four ASCII characters read as a little-endian u32.
constexpr uint32_t sectionId(const char (&s)[5]) {
    return uint32_t(uint8_t(s[0])) | uint32_t(uint8_t(s[1])) << 8 | uint32_t(uint8_t(s[2])) << 16 |
           uint32_t(uint8_t(s[3])) << 24;
}
inline constexpr uint32_t kSectionTree = sectionId("TREE");        // required
inline constexpr uint32_t kSectionGstacks = sectionId("GSTK");     // required
inline constexpr uint32_t kSectionHfDirectory = sectionId("HDIR"); // required
inline constexpr uint32_t kSectionHfData = sectionId("HDAT");      // required
inline constexpr uint32_t kSectionPalette = sectionId("PALT");     // required
inline constexpr uint32_t kSectionMipmaps = sectionId("MIPS");     // optional
inline constexpr uint32_t kSectionAttributes = sectionId("ATTR");  // optional
inline constexpr uint32_t kSectionGeoref = sectionId("GEOR");      // optional
inline constexpr uint32_t kSectionMetadata = sectionId("META");    // optional
inline constexpr uint32_t kSectionFeatures = sectionId("FEAT");    // required where present (format 1.1)
inline constexpr uint32_t kSectionVariables = sectionId("VARS");   // required where present (format 1.1, Variables)
inline constexpr uint32_t kSectionBrickDirectory = sectionId("BDIR");  // format 1.1, Brick_Intervals
inline constexpr uint32_t kSectionBrickData = sectionId("BDAT");       // format 1.1, Brick_Intervals
inline constexpr uint32_t kFeatureSectionSize = 64;                // Feature_Bits u64 + 56 reserved bytes

// FEAT Feature_Bits (spec §15.1). kFeaturesImplemented: the bits this library reads; a
// file with any other bit set is rejected with kUnsupportedVersion.
inline constexpr uint64_t kFeatureCodec5 = uint64_t(1) << 0;     // heightfield records with Codec = 5 (rice)
inline constexpr uint64_t kFeatureBricks = uint64_t(1) << 4;     // brick intervals, BDIR and BDAT
inline constexpr uint64_t kFeatureVariables = uint64_t(1) << 6;  // a VARS section and one tree per variable
inline constexpr uint64_t kFeatureCompressed = uint64_t(1) << 8;  // sections stored LZMA2-compressed (Section_Flags bit 1)
inline constexpr uint64_t kFeatureCodec6 = uint64_t(1) << 9;      // heightfield records with Codec = 6 (MED residual bytes)
inline constexpr uint64_t kFeaturesImplemented =
    kFeatureCodec5 | kFeatureBricks | kFeatureVariables | kFeatureCompressed | kFeatureCodec6;

// The Feature_Bits a file of q needs: 0 when q uses only format 1.0.
uint64_t requiredFeatures(const QuadStack& q);

inline constexpr uint32_t kSectionFlagRequired = 1u;  // Section_Flags bit 0
// Section_Flags bits 8..15: the Tree_Index of a tree section in a file with Variables
// (spec §15.2); 0 for the shared sections and in every other file.
inline constexpr uint32_t kTreeIndexShift = 8;
inline constexpr uint32_t kTreeIndexMask = 0xFF00u;
inline constexpr uint32_t kMaxVariables = 256;       // Tree_Index is 8 bits
inline constexpr uint32_t kMaxVariableNameBytes = 255;

std::string sectionName(uint32_t id);  // "TREE", or "0x12345678" when not printable

// Options of readFile/readMemory. The limits are the reader limits of the spec's §13;
// exceeding one gives kLimitExceeded.
struct ReadOptions {
    // Section checksums (XXH64, spec §14). The header checksum is always verified. With
    // false, a damaged section can load, but the structural checks still make every query
    // memory-safe (spec §11.4): turn off only for files that are trusted.
    bool verifyChecksums = true;
    // Also full validation (spec §11.3): validateInvariant, O(columns × m), then
    // verifyMipmaps when the file has a MIPS section, O(heightfield samples).
    bool checkInvariant = false;
    uint64_t maxBytes = uint64_t(1) << 40;    // largest file accepted (bytes)
    uint64_t maxNodes = uint64_t(1) << 31;    // most quadtree nodes
    uint64_t maxColumns = uint64_t(1) << 36;  // most columns, Width × Height
    uint32_t maxDepth = 1u << 30;             // largest Depth (voxels)
    // Full validation's work bound (validateInvariant): columns under varying tops per
    // byte of the core sections. A file that needs more is refused with kLimitExceeded.
    uint64_t maxValidationWorkPerByte = kDefaultValidationWorkPerByte;
    // readFile maps the file (zero-copy). A mapping is only as stable as the file: when
    // another program truncates it in place (`cp new.qs f.qs`, not an atomic rename), a
    // query that touches a page past the new end gets SIGBUS, which kills the process.
    // With false the file is read into memory once, and later changes to it are not seen.
    // Files that are replaced by rename (every writer of this library) are safe either way.
    // A compact file (WriteOptions::Storage::kCompact) is decoded at load: its compressed
    // sections and codec 6 heightfields into memory of their own.
    bool mapFile = true;
    // A file of several variables (VARS, spec §15.2): the variable readFile returns, by
    // name (kNotFound when the file has none of that name). Empty: variable 0, the one
    // whose type and nodata the header holds; FileInfo::variables then lists the others,
    // so a caller can tell that the file holds more. Ignored for a file without VARS,
    // except that a non-empty name there is kNotFound (its one variable has no name).
    // readDataset (qs/dataset.h) reads every variable.
    std::string variable;
};

// One section directory entry as read from a file.
struct SectionInfo {
    uint32_t id = 0;
    uint32_t flags = 0;
    uint64_t offset = 0;
    uint64_t size = 0;
    uint64_t checksum = 0;
    uint32_t tree = 0;  // Tree_Index (Section_Flags bits 8..15) in a file with Variables, else 0
    // Compressed_Sections (spec §15.5): the section's size once decompressed; 0 when it is
    // stored as it is (offset and size are always those of the bytes in the file).
    uint64_t uncompressedSize = 0;
};

// One entry of the VARS section (spec §15.2): what a variable is. Its tree sections are
// those whose Tree_Index is `tree`.
struct VariableInfo {
    std::string name;   // 1..255 bytes of UTF-8, unique in the file
    std::string units;  // may be empty
    AttrType type = AttrType::kU8;
    std::optional<uint32_t> nodata;
    // The value a stored code v stands for is v × scaleFactor + addOffset (CF's
    // scale_factor / add_offset; 1 and 0 for codes that are the values themselves).
    double scaleFactor = 1.0;
    double addOffset = 0.0;
    uint32_t tree = 0;
};

struct FileInfo {
    uint16_t major = 0, minor = 0;
    uint64_t features = 0;  // FEAT Feature_Bits; 0 without a FEAT section
    uint64_t fileSize = 0;
    std::vector<SectionInfo> sections;
    std::vector<VariableInfo> variables;  // the VARS entries; empty in a file without VARS
};

// Opens `path` for reading without blocking (O_NONBLOCK, so that a FIFO or a device
// cannot hang the open) and checks with fstat that it is a regular file; then clears
// O_NONBLOCK. Returns the descriptor (the caller closes it); kIoError naming the path
// and what it is otherwise. `what` prefixes the messages (e.g. "raw input").
Expected<int> openRegularFile(const std::string& path, const std::string& what = "file");
// The same check for readers that open files by name (NetCDF, OpenVDB, GDAL).
Status checkRegularFile(const std::string& path, const std::string& what = "file");

// Opens and maps a file and runs the load checks of the spec's §11.1 in their order,
// including the layout of an optional MIPS section (MipmapView::open), and full
// validation when options.checkInvariant. The QuadStack keeps the mapping alive;
// queries read it in place. Safe on untrusted files: a file is rejected with the numbered
// code of the first check that fails (spec §12; kIoError when it cannot be opened or
// mapped) and a message naming the field and its offset; working memory stays
// proportional to the file's size. `info`, when given, receives the header's version and
// the section directory of a file that loaded.
Expected<QuadStack> readFile(const std::string& path, const ReadOptions& options = {},
                             FileInfo* info = nullptr);
// The same checks on bytes in memory. When `keepAlive` owns `bytes` and they are 8-byte
// aligned they are used in place; otherwise they are copied.
Expected<QuadStack> readMemory(std::span<const uint8_t> bytes, const ReadOptions& options = {},
                               FileInfo* info = nullptr, std::shared_ptr<const void> keepAlive = {});

struct WriteOptions {
    // Extra optional sections to write verbatim (e.g. for tests of unknown sections).
    struct ExtraSection {
        uint32_t id;
        uint32_t flags;
        std::vector<uint8_t> bytes;
    };
    std::vector<ExtraSection> extraSections;
    bool writeMipmaps = true;  // write the MIPS section when the QuadStack has one
    // How the file stores what it holds (format-spec §15.4, §15.5):
    // - kMapped: the sections hold the in-memory arrays verbatim, so a reader maps the
    //   file and queries it in place (format 1.0 unless the QuadStack uses a 1.1 feature);
    // - kCompact: every non-constant heightfield as codec 6 (MED residual codes), and
    //   every section that LZMA2 makes smaller by at least 64 bytes stored
    //   compressed (format 1.1, features Codec_6 and Compressed_Sections). A reader
    //   decompresses and transcodes at load into the same in-memory QuadStack (heightfields
    //   in the codec `auto` chooses), so loading costs a decode of the file.
    enum class Storage : uint8_t { kMapped, kCompact };
    Storage storage = Storage::kMapped;
    uint32_t compressionPreset = 6;  // kCompact: the LZMA2 preset, 0 (fast) to 9 (smallest)
    bool residualHeightfields = true;  // kCompact: heightfields as codec 6 (else as they are)
    bool compressSections = true;      // kCompact: LZMA2 sections (else stored as they are)
    unsigned threads = 0;            // kCompact: threads that encode and compress (0: all)
    // kCompact: a section larger than twice this is compressed in parts of this many bytes,
    // in parallel, each part starting with an LZMA2 dictionary reset (one stream all the
    // same, spec §15.5; a reader decodes the parts in parallel too). The bytes depend on it,
    // never on `threads`. 0: the default, 16 MiB.
    uint64_t compressionPartBytes = 0;
};

// The bytes of a .qs file. Deterministic: the same QuadStack gives the same bytes.
Expected<std::vector<uint8_t>> serialize(const QuadStack& qs, const WriteOptions& options = {});

// Writes atomically: to a temporary file in the target's folder, fsync, rename over the
// target, fsync the folder (qs::AtomicFile, qs/atomic_file.h: the mode, owner and group of
// the file replaced are kept, a symbolic link is followed, SIGINT/SIGTERM remove the
// temporary file). An interrupted write leaves any older file intact. Refuses, before
// writing anything, what a reader would reject (checkWritable).
Status writeFile(const QuadStack& qs, const std::string& path, const WriteOptions& options = {});

// Writes arbitrary bytes atomically (same protocol); used by every writer in the project.
Status writeFileAtomic(const std::string& path, std::span<const uint8_t> bytes);

// XXH64 (seed 0) of bytes: the checksum of the format.
uint64_t checksum64(std::span<const uint8_t> bytes);

}  // namespace qs
