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
// features: the file's Feature_Bits (0: a 1.0 file, without FEAT).
Expected<std::vector<PendingSection>> encodeSections(const QuadStack& q, const WriteOptions& options,
                                                     uint64_t& features);
// WriteOptions::Storage::kCompact on the sections of a file (trees: the QuadStack of each
// Tree_Index): codec 6 heightfields and compressed sections, their bits added to features.
Status compactSections(std::span<const QuadStack* const> trees, const WriteOptions& options,
                       std::vector<PendingSection>& sections, uint64_t& features);
// The pieces encodeSections is made of, for files of several variables: the five required
// sections of one tree, and its optional MIPS and ATTR, with Tree_Index `tree`; the
// shared GEOR, META and extra sections.
void encodeTreeSections(const QuadStack& q, uint32_t tree, std::vector<PendingSection>& out);
void encodeTreeOptional(const QuadStack& q, uint32_t tree, const WriteOptions& options,
                        std::vector<PendingSection>& out);
Status encodeShared(const std::optional<Georeference>& georef, const std::string& metadata,
                    const WriteOptions& options, std::vector<PendingSection>& out);
// The FEAT section for Feature_Bits `features`.
PendingSection encodeFeatures(uint64_t features);
// VARS (spec §15.2) and its decoder: entries in order, Tree_Index = position.
std::vector<uint8_t> encodeVariables(const std::vector<VariableInfo>& vars);
Status decodeVariables(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing,
                       std::vector<VariableInfo>& vars);
// A variable's fields as the reader checks them (name length, type, nodata, scale and
// offset); kInvalidArgument naming the field. The reader reports kCorrupt.
Status checkVariableInfo(const VariableInfo& v);

// allowTrailing: the file is of a newer minor version, which may append fields.
Status decodeAttributes(std::span<const uint8_t> bytes, uint64_t offset, AttrType type, bool allowTrailing,
                        AttributeTable& table);
Status decodeGeoref(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing, Georeference& g);

// --- compact storage (compact.cpp, spec §15.4, §15.5) --------------------------------

constexpr uint8_t kCodec6 = 6;                         // a heightfield as MED residual bytes (file only)
constexpr uint32_t kSectionFlagCompressed = 1u << 1;   // Section_Flags bit 1 under Compressed_Sections
constexpr uint32_t kCompressedHeaderSize = 16;         // Compression, Dictionary_Size, Uncompressed_Size
// The codec 6 payload of heights (w × h, row-major) appended to out; rec gets codec,
// base and offset (its depth is kept).
void encodeCodec6(std::span<const uint32_t> heights, uint32_t w, uint32_t h, layout::HeightfieldRecord& rec,
                  std::vector<uint8_t>& out);
// A codec 6 payload's heights and its stated domain (at most plane.w x plane.h); kCorrupt
// naming the byte otherwise.
Status decodeCodec6(const layout::HeightfieldRecord& rec, std::span<const uint8_t> payload, const Dims& plane,
                    uint32_t& w, uint32_t& h, std::vector<uint32_t>& heights);
// The HDIR and HDAT bytes of q with every non-constant heightfield as codec 6; any:
// whether one is.
Status storeCodec6(const QuadStack& q, unsigned threads, std::vector<uint8_t>& hdir, std::vector<uint8_t>& hdat,
                   bool& any);
// A codec 6 record's index and the domain its payload states (checked against its owner's
// rectangle once the structure is known).
struct StatedDomain {
    uint32_t record, w, h;
};
// Replaces sec's heightfield directory and data by owned copies in which every codec 6
// record is transcoded (qs::encodeHeightfield under auto, or on the quantised grid of the
// heights' common factor where that is smaller); backing then keeps them and
// the previous backing alive. hdirOffset: for messages.
Status transcodeCodec6(QuadStackSections& sec, std::shared_ptr<const void>& backing, uint64_t hdirOffset,
                       const Dims& dims, std::vector<StatedDomain>& stated);
// The BDIR and BDAT bytes of q with its bricks in their storage form (brick_codec.h
// encodeStoredBrick) where that is at most 16 times the block codes; any: whether one is.
Status storeBricks(const QuadStack& q, unsigned threads, std::vector<uint8_t>& bdir, std::vector<uint8_t>& bdat,
                   bool& any);
// Re-encodes every brick of q stored in its storage form as encodeBrick codes it (the
// builder's choice), so that a compact file loads into the bricks a mapped one holds: each
// whole-byte packed brick wider than its values need, and with everyWholeByteBrick (a
// compressed BDAT, where the writer put them) every whole-byte packed brick. q passed
// validateStructure.
Status transcodeStoredBricks(QuadStack& q, bool everyWholeByteBrick);
// Stores every section but FEAT that LZMA2 (at `preset`) makes smaller by at least 64
// bytes compressed, with Section_Flags bit 1; true when one is.
// Sections above twice `part` bytes (0: 16 MiB) are compressed in parts (WriteOptions::
// compressionPartBytes).
bool compressSections(std::vector<PendingSection>& sections, uint32_t preset, unsigned threads, uint64_t part);
// The bytes of one compressed section (header and LZMA2 stream); kCorrupt with `where`.
Status decompressSection(std::span<const uint8_t> stored, uint64_t maxBytes, const std::string& where,
                         std::vector<uint8_t>& out);

// --- container (container.cpp) -------------------------------------------------------

// A file after the container steps of the spec's §11.1 (steps 0-9 and the FEAT and VARS
// checks): its header fields and directory. The trees are loaded by loadTree.
struct Container {
    std::span<const uint8_t> file;
    Dims dims;
    AttrType type = AttrType::kU8;  // the header's: variable 0's
    std::optional<uint32_t> nodata;
    FileInfo info;
    // Compressed_Sections: `file` is then an image of the file with every compressed
    // section decompressed past its end (info.sections point there), `owned` keeps it, and
    // `stored` is the directory as in the file (what FileInfo reports).
    std::shared_ptr<const void> owned;
    std::vector<SectionInfo> stored;
    // Compressed HDAT and BDAT sections decompress into buffers of their own (by section
    // index; null for the others), not into the image: a reader that transcodes them
    // (codec 6, bricks in their storage form) then frees them once the tree is loaded.
    // Their SectionInfo keeps the offset in the file and takes the decompressed size.
    // (operator new aligns them to 16 bytes, more than any record needs.)
    std::vector<std::shared_ptr<const std::vector<uint8_t>>> separate;
    // A section's bytes: its own buffer, or the image (or file) at its offset.
    std::span<const uint8_t> bytes(const SectionInfo& s) const {
        const size_t i = size_t(&s - info.sections.data());
        if (i < separate.size() && separate[i])
            return {separate[i]->data(), separate[i]->size()};
        return file.subspan(size_t(s.offset), size_t(s.size));
    }
    std::shared_ptr<const std::vector<uint8_t>> separateOf(const SectionInfo& s) const {
        const size_t i = size_t(&s - info.sections.data());
        return i < separate.size() ? separate[i] : nullptr;
    }
};
// Compressed_Sections (spec §15.5): decompresses c's compressed sections as above.
Status decompressSections(Container& c, const ReadOptions& opt);
Expected<Container> parseContainer(std::span<const uint8_t> file, const ReadOptions& opt);
// Steps 10-12 on the tree of one variable (index into info.variables; 0 for a file without
// VARS): its required sections, structure, MIPS layout and ATTR.
Expected<QuadStack> loadTree(const Container& c, uint32_t variable, const ReadOptions& opt,
                             std::shared_ptr<const void> backing);
// The end of step 12: the shared GEOR (and META), set on every tree.
Status loadShared(const Container& c, std::vector<QuadStack>& trees);
// loadTree for every variable in order, loadShared, then (opt.checkInvariant) validateTree
// of each: the QuadStacks of a file's variables, index = variable.
Expected<std::vector<QuadStack>> loadVariables(const Container& c, const ReadOptions& opt,
                                               std::shared_ptr<const void> backing);
// "variable 'NAME' (Tree_Index k): " for messages about a tree of a file with VARS; "" otherwise.
std::string variableContext(const FileInfo& info, uint32_t variable);
// Full validation (§11.3) of one tree: the invariant, then the MIPS texels; errors prefixed by who.
Status validateTree(const QuadStack& q, const std::string& who, unsigned threads, uint64_t maxWorkPerByte);

// The reading procedure of the spec's §11.1 over the bytes of a whole file; backing keeps
// them alive for the QuadStack's sections. The variable of opt.variable.
Expected<QuadStack> parse(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
                          std::shared_ptr<const void> backing);
// The bytes of a file and what keeps them alive (a mapping or a copy, 8-byte aligned).
struct FileBytes {
    std::span<const uint8_t> bytes;
    std::shared_ptr<const void> backing;
};
// readFile's open, map or read (posix.cpp).
Expected<FileBytes> loadFile(const std::string& path, const ReadOptions& options);
// Bytes in memory, used in place when keepAlive owns them and they are 8-byte aligned,
// else copied.
FileBytes alignedBytes(std::span<const uint8_t> bytes, std::shared_ptr<const void> keepAlive);
// The file header and directory around sections, laid out as §5 says.
std::vector<uint8_t> assemble(const Dims& dims, AttrType type, std::optional<uint32_t> nodata, uint16_t minor,
                              const std::vector<PendingSection>& sections);

}  // namespace qs::io_detail
