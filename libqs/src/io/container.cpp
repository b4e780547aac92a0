// The .qs container, version 1.0 (format-spec/quadstack-format.md): header, section
// directory and padding around the sections (their codecs are sections.cpp), and the
// reader's steps in the order of the spec. Files and mappings are posix.cpp.
#include <xxhash.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>
#include <string>

#include "container.h"
#include "qs/detail/bytes.h"
#include "qs/inspect.h"
#include "qs/mipmap.h"

namespace qs {

using detail::ByteReader;
using detail::ByteWriter;
using namespace io_detail;

bool io_detail::isKnown(uint32_t id) {
    return id == kSectionTree || id == kSectionGstacks || id == kSectionHfDirectory || id == kSectionHfData ||
           id == kSectionPalette || id == kSectionMipmaps || id == kSectionAttributes || id == kSectionGeoref ||
           id == kSectionMetadata || id == kSectionFeatures || id == kSectionVariables || id == kSectionBrickDirectory ||
           id == kSectionBrickData;
}

namespace {

// Header_Checksum: XXH64 (seed 0) of header bytes [0, 56) followed by the directory
// [64, dirEnd); the checksum field itself is not covered.
uint64_t headerChecksum64(const uint8_t* file, uint64_t dirEnd) {
    std::vector<uint8_t> covered(file, file + 56);  // at most 56 + 1024 * 32 bytes
    covered.insert(covered.end(), file + kHeaderSize, file + dirEnd);
    return XXH64(covered.data(), covered.size(), 0);
}

std::string num(uint64_t v) { return std::to_string(v); }
std::string hexText(uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%llX", static_cast<unsigned long long>(v));
    return buf;
}

}  // namespace

uint64_t checksum64(std::span<const uint8_t> bytes) { return XXH64(bytes.data(), bytes.size(), 0); }

std::string sectionName(uint32_t id) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char c = char((id >> (8 * i)) & 0xFF);
        if (c < 0x20 || c > 0x7E) {
            char buf[16];
            std::snprintf(buf, sizeof buf, "0x%08X", id);
            return buf;
        }
        s += c;
    }
    return s;
}

uint64_t requiredFeatures(const QuadStack& q) {
    uint64_t bits = q.sections().bricks.empty() ? 0 : kFeatureBricks;
    for (const auto& r : q.sections().heightfields)
        if (r.codec == uint8_t(layout::HfCodec::kRice)) return bits | kFeatureCodec5;
    return bits;
}

std::vector<uint8_t> io_detail::assemble(const Dims& d, AttrType type, std::optional<uint32_t> nodata, uint16_t minor,
                                         const std::vector<PendingSection>& sections) {
    const uint64_t dirEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * sections.size();
    std::vector<uint64_t> offsets;
    uint64_t cursor = align64(dirEnd);
    for (const auto& s : sections) {
        offsets.push_back(cursor);
        cursor = align64(cursor + s.bytes.size());
    }
    const uint64_t fileSize = sections.empty() ? dirEnd : offsets.back() + sections.back().bytes.size();

    std::vector<uint8_t> out;
    out.reserve(size_t(fileSize));
    ByteWriter w(out);
    w.bytes(kMagic, 8);
    w.u16(kFormatMajor);
    w.u16(minor);
    w.u32(nodata ? kHeaderFlagNodata : 0);
    w.u32(d.w);
    w.u32(d.h);
    w.u32(d.d);
    w.u8(uint8_t(type));
    w.u8(0), w.u8(0), w.u8(0);
    w.u32(nodata.value_or(0));
    w.u32(uint32_t(sections.size()));
    w.u64(kHeaderSize);
    w.u64(fileSize);
    w.u64(0);  // Header_Checksum, filled below
    for (size_t i = 0; i < sections.size(); ++i) {
        w.u32(sections[i].id);
        w.u32(sections[i].flags);
        w.u64(offsets[i]);
        w.u64(sections[i].bytes.size());
        w.u64(checksum64(sections[i].bytes));
    }
    const uint64_t hc = headerChecksum64(out.data(), dirEnd);
    std::memcpy(out.data() + 56, &hc, 8);
    for (size_t i = 0; i < sections.size(); ++i) {
        out.resize(size_t(offsets[i]), 0);
        w.bytes(sections[i].bytes.data(), sections[i].bytes.size());
    }
    return out;
}

Expected<std::vector<uint8_t>> serialize(const QuadStack& q, const WriteOptions& options) {
    // What the reader would reject is refused before a byte is produced (qs::checkWritable,
    // the same checks the load steps below make).
    QS_RETURN_IF_ERROR(checkWritable(q));
    const auto& sec = q.sections();
    if (sec.nodes.empty() || sec.heightfields.empty())
        return Status(ErrorCode::kInvalidArgument, "cannot serialise an empty QuadStack");
    uint64_t features = 0;
    QS_ASSIGN_OR_RETURN(std::vector<PendingSection> sections, encodeSections(q, options, features));
    // Format 1.1 only where a 1.1 feature is used (encodeSections adds FEAT then).
    return assemble(q.dims(), q.type(), q.nodata(), features ? kFormatMinorFeatures : kFormatMinor, sections);
}

// The reading procedure of format-spec/quadstack-format.md §11.1: the steps run in the
// order of the spec, so a file with one defect gives the error code the spec names.
Expected<Container> io_detail::parseContainer(std::span<const uint8_t> file, const ReadOptions& opt) {
    auto err = [](ErrorCode c, const std::string& m) { return Status(c, m); };
    const uint64_t size = file.size();
    if (size > opt.maxBytes)
        return err(ErrorCode::kLimitExceeded, "file of " + num(size) + " bytes exceeds the limit of " + num(opt.maxBytes));
    // Step 1: magic, over the bytes that exist (a short prefix of a valid file is truncated, not foreign).
    if (size > 0 && std::memcmp(file.data(), kMagic, size_t(std::min<uint64_t>(size, 8))) != 0)
        return err(ErrorCode::kBadMagic, "not a QuadStack file (magic bytes at offset 0 do not match)");
    if (size < kHeaderSize)
        return err(ErrorCode::kTruncated, "file of " + num(size) + " bytes is shorter than the 64-byte header");
    ByteReader r(file.first(kHeaderSize), "header");
    uint8_t magic[8];
    for (auto& b : magic) QS_RETURN_IF_ERROR(r.u8(b, "Magic_Number"));
    uint16_t major = 0, minor = 0;
    uint32_t flags = 0, nodata = 0, count = 0;
    Dims dims;
    uint8_t type = 0, res[3];
    uint64_t dirOffset = 0, fileSize = 0, headerChecksum = 0;
    QS_RETURN_IF_ERROR(r.u16(major, "Version_Major"));
    QS_RETURN_IF_ERROR(r.u16(minor, "Version_Minor"));
    QS_RETURN_IF_ERROR(r.u32(flags, "Header_Flags"));
    QS_RETURN_IF_ERROR(r.u32(dims.w, "Width"));
    QS_RETURN_IF_ERROR(r.u32(dims.h, "Height"));
    QS_RETURN_IF_ERROR(r.u32(dims.d, "Depth"));
    QS_RETURN_IF_ERROR(r.u8(type, "Attribute_Type"));
    for (auto& b : res) QS_RETURN_IF_ERROR(r.u8(b, "Reserved"));
    QS_RETURN_IF_ERROR(r.u32(nodata, "Nodata_Value"));
    QS_RETURN_IF_ERROR(r.u32(count, "Section_Count"));
    QS_RETURN_IF_ERROR(r.u64(dirOffset, "Directory_Offset"));
    QS_RETURN_IF_ERROR(r.u64(fileSize, "File_Size"));
    QS_RETURN_IF_ERROR(r.u64(headerChecksum, "Header_Checksum"));
    // Step 2: version. Another major version may lay out everything after offset 12 differently.
    if (major != kFormatMajor)
        return err(ErrorCode::kUnsupportedVersion, "file format version " + num(major) + "." + num(minor) +
                                                       " is not supported by this reader (" + num(kFormatMajor) +
                                                       ".x)");
    // Step 3: the directory and the header checksum that covers it.
    if (count > kMaxSections)
        return err(ErrorCode::kLimitExceeded, "header field Section_Count at offset 36 is " + num(count) +
                                                  " (at most " + num(kMaxSections) + ")");
    const uint64_t dirEnd = kHeaderSize + uint64_t(kDirectoryEntrySize) * count;
    if (dirEnd > size)
        return err(ErrorCode::kTruncated, "section directory of " + num(count) + " entries ends at " + num(dirEnd) +
                                              ", past the end of the file (" + num(size) + " bytes)");
    if (headerChecksum64(file.data(), dirEnd) != headerChecksum)
        return err(ErrorCode::kChecksumMismatch, "header field Header_Checksum at offset 56 does not match the header "
                                                 "and section directory");
    // Step 4: header fields.
    if (fileSize > size)
        return err(ErrorCode::kTruncated, "file is " + num(size) + " bytes, header field File_Size declares " +
                                              num(fileSize));
    if (fileSize < size)
        return err(ErrorCode::kCorrupt, "file is " + num(size) + " bytes, header field File_Size declares only " +
                                            num(fileSize));
    if (dirOffset != kHeaderSize)
        return err(ErrorCode::kCorrupt, "header field Directory_Offset at offset 40 is " + num(dirOffset) +
                                            " (expected 64)");
    if (flags & kReservedFlagBits)
        return err(ErrorCode::kCorrupt, "header field Header_Flags at offset 12 has reserved bits set");
    if (type != 1 && type != 2 && type != 4)
        return err(ErrorCode::kCorrupt, "header field Attribute_Type at offset 28 is " + num(type) +
                                            " (expected 1, 2 or 4)");
    if (res[0] | res[1] | res[2]) return err(ErrorCode::kCorrupt, "header reserved bytes 29..31 are not zero");
    const bool hasNodata = flags & kHeaderFlagNodata;
    if (!hasNodata && nodata != 0)
        return err(ErrorCode::kCorrupt, "header field Nodata_Value at offset 32 is " + num(nodata) +
                                            " but Has_Nodata is clear (expected 0)");
    if (hasNodata) {
        if (Status n = checkNodata(nodata, AttrType(type)); !n)
            return err(ErrorCode::kCorrupt, "header field Nodata_Value at offset 32: " + n.message());
    }
    // Step 5: dimensions.
    if (dims.w == 0 || dims.h == 0 || dims.d == 0)
        return err(ErrorCode::kCorrupt, "header dimensions " + num(dims.w) + "x" + num(dims.h) + "x" + num(dims.d) +
                                            " have a zero extent");
    Status dimsOk = checkDims(dims, AttrType(type));
    if (!dimsOk) return dimsOk.withContext("header: ");
    if (dims.columns() > opt.maxColumns || dims.d > opt.maxDepth)
        return err(ErrorCode::kLimitExceeded, "dimensions " + num(dims.w) + "x" + num(dims.h) + "x" + num(dims.d) +
                                                  " exceed the reader's limits");

    // Step 6: directory entries, each at the first 64-aligned offset after the previous one.
    FileInfo fi;
    fi.major = major;
    fi.minor = minor;
    fi.fileSize = size;
    ByteReader dr(file.subspan(kHeaderSize, size_t(dirEnd - kHeaderSize)), "section directory", kHeaderSize);
    // (Section_Id, Tree_Index): a file with Variables may hold one TREE per variable; in
    // any other file Tree_Index is not read, and the ids alone must differ (checked with FEAT).
    std::set<std::pair<uint32_t, uint32_t>> ids;
    uint64_t end = dirEnd;
    for (uint32_t i = 0; i < count; ++i) {
        SectionInfo s;
        QS_RETURN_IF_ERROR(dr.u32(s.id, "Section_Id"));
        QS_RETURN_IF_ERROR(dr.u32(s.flags, "Section_Flags"));
        QS_RETURN_IF_ERROR(dr.u64(s.offset, "Section_Offset"));
        QS_RETURN_IF_ERROR(dr.u64(s.size, "Section_Size"));
        QS_RETURN_IF_ERROR(dr.u64(s.checksum, "Section_Checksum"));
        const std::string where = "directory entry " + num(i) + " (" + sectionName(s.id) + ") at offset " +
                                  num(kHeaderSize + uint64_t(kDirectoryEntrySize) * i);
        if (s.flags & kReservedFlagBits) return err(ErrorCode::kCorrupt, where + ": reserved Section_Flags bits set");
        if (s.offset != align64(end))
            return err(ErrorCode::kCorrupt, where + ": Section_Offset is " + num(s.offset) + ", expected " +
                                                num(align64(end)));
        if (s.offset > size || s.size > size - s.offset)
            return err(ErrorCode::kTruncated, where + ": bytes [" + num(s.offset) + ", " + num(s.offset + s.size) +
                                                  ") run past the end of the file (" + num(size) + " bytes)");
        s.tree = (s.flags & kTreeIndexMask) >> kTreeIndexShift;
        if (!ids.insert({s.id, s.tree}).second)
            return err(ErrorCode::kCorrupt,
                       where + ": duplicate Section_Id" + (s.tree ? " with Tree_Index " + num(s.tree) : std::string()));
        if (!isKnown(s.id) && (s.flags & kSectionFlagRequired))
            return err(ErrorCode::kUnknownRequiredSection, where + ": unknown section marked required");
        end = s.offset + s.size;
        fi.sections.push_back(s);
    }
    if (end != size)
        return err(ErrorCode::kCorrupt, "the last section ends at " + num(end) + ", the file at " + num(size));
    // Step 7: padding is zero, so every byte of a file is either checksummed or checked.
    {
        uint64_t pos = dirEnd;
        for (const auto& s : fi.sections) {
            for (uint64_t p = pos; p < s.offset; ++p)
                if (file[size_t(p)] != 0)
                    return err(ErrorCode::kCorrupt, "padding byte at offset " + num(p) + " before section " +
                                                        sectionName(s.id) + " is not zero");
            pos = s.offset + s.size;
        }
    }
    // Step 8: section checksums, including sections this reader skips.
    if (opt.verifyChecksums)
        for (const auto& s : fi.sections)
            if (checksum64(file.subspan(size_t(s.offset), size_t(s.size))) != s.checksum)
                return err(ErrorCode::kChecksumMismatch, "section " + sectionName(s.id) + " at offset " +
                                                             num(s.offset) + ": checksum does not match");

    const uint8_t* base = file.data();
    auto find = [&](uint32_t id) -> const SectionInfo* {
        for (const auto& s : fi.sections)
            if (s.id == id && s.tree == 0) return &s;
        return nullptr;
    };
    // The FEAT gate (spec §15.1): the features the file declares, each one this reader
    // implements, and no record of an undeclared feature.
    if (const SectionInfo* feat = find(kSectionFeatures)) {
        const std::string where = "section FEAT at offset " + num(feat->offset);
        if (minor < kFormatMinorFeatures)
            return err(ErrorCode::kCorrupt, where + ": a FEAT section in a file of format version 1.0");
        if (!(feat->flags & kSectionFlagRequired))
            return err(ErrorCode::kCorrupt, where + ": FEAT must have the Required flag");
        if (feat->size != kFeatureSectionSize)
            return err(ErrorCode::kCorrupt, where + ": size " + num(feat->size) + " (expected 64)");
        uint64_t bits = 0;
        std::memcpy(&bits, base + feat->offset, 8);
        if (bits == 0) return err(ErrorCode::kCorrupt, where + ": Feature_Bits is zero");
        for (uint32_t i = 8; i < kFeatureSectionSize; ++i)
            if (base[feat->offset + i])
                return err(ErrorCode::kCorrupt, "FEAT reserved byte at offset " + num(feat->offset + i) + " is not zero");
        if (bits & ~kFeaturesImplemented)
            return err(ErrorCode::kUnsupportedVersion, where + ": Feature_Bits 0x" + hexText(bits) +
                                                           " has features this reader does not implement (it "
                                                           "implements 0x" +
                                                           hexText(kFeaturesImplemented) + ")");
        fi.features = bits;
    }
    // Compressed_Sections (spec §15.5): Section_Flags bit 1 means a compressed section only
    // in a file that declares the feature (elsewhere it is an unused bit, ignored).
    Container c;
    c.file = file;
    c.info.features = fi.features;
    c.info.sections = fi.sections;
    QS_RETURN_IF_ERROR(decompressSections(c, opt));
    if (c.owned) {
        file = c.file;
        fi.sections = c.info.sections;
        base = file.data();
    }
    // Variables (spec §15.2): VARS, then every tree section's Tree_Index against it.
    if (!(fi.features & kFeatureVariables)) {
        // Tree_Index is an unused bit field here: sections are told apart by id alone.
        std::set<uint32_t> seen;
        for (auto& s : fi.sections) {
            if (!seen.insert(s.id).second)
                return err(ErrorCode::kCorrupt, "section " + sectionName(s.id) + " at offset " + num(s.offset) +
                                                    ": duplicate Section_Id");
            s.tree = 0;
        }
        if (const SectionInfo* v = find(kSectionVariables))
            return err(ErrorCode::kCorrupt, "section VARS at offset " + num(v->offset) +
                                                " in a file whose FEAT does not declare Variables (bit 6)");
    } else {
        const SectionInfo* v = find(kSectionVariables);
        if (!v) return err(ErrorCode::kCorrupt, "FEAT declares Variables (bit 6) but required section VARS is missing");
        QS_RETURN_IF_ERROR(decodeVariables(file.subspan(size_t(v->offset), size_t(v->size)), v->offset,
                                           minor > kFormatMinorFeatures, fi.variables));
        const VariableInfo& v0 = fi.variables[0];
        if (v0.type != AttrType(type) || v0.nodata != (hasNodata ? std::optional<uint32_t>(nodata) : std::nullopt))
            return err(ErrorCode::kCorrupt, "section VARS at offset " + num(v->offset) + ": variable 0 ('" + v0.name +
                                                "') has another Attribute_Type or nodata than the header");
        const uint64_t count = fi.variables.size();
        for (const auto& s : fi.sections) {
            const bool perTree = s.id == kSectionTree || s.id == kSectionGstacks || s.id == kSectionHfDirectory ||
                                 s.id == kSectionHfData || s.id == kSectionPalette || s.id == kSectionMipmaps ||
                                 s.id == kSectionAttributes || s.id == kSectionBrickDirectory ||
                                 s.id == kSectionBrickData;
            const std::string where = "section " + sectionName(s.id) + " at offset " + num(s.offset);
            if (perTree && s.tree >= count)
                return err(ErrorCode::kCorrupt, where + ": Tree_Index " + num(s.tree) + " names no variable (VARS has " +
                                                    num(count) + ")");
            if (!perTree && isKnown(s.id) && s.tree != 0)
                return err(ErrorCode::kCorrupt, where + ": Tree_Index " + num(s.tree) + " on a shared section (expected 0)");
        }
    }
    c.dims = dims;
    c.type = AttrType(type);
    c.nodata = hasNodata ? std::optional<uint32_t>(nodata) : std::nullopt;
    c.info = std::move(fi);
    return c;
}

Expected<QuadStack> io_detail::loadTree(const Container& c, uint32_t variable, const ReadOptions& opt,
                                        std::shared_ptr<const void> backing) {
    auto err = [](ErrorCode code, const std::string& m) { return Status(code, m); };
    const FileInfo& fi = c.info;
    const uint32_t tree = fi.variables.empty() ? 0 : fi.variables[variable].tree;
    // Messages about a tree other than variable 0's name the variable.
    const std::string who = variableContext(fi, variable);
    auto find = [&](uint32_t id, uint32_t t) -> const SectionInfo* {
        for (const auto& s : fi.sections)
            if (s.id == id && s.tree == t) return &s;
        return nullptr;
    };
    // Step 10: the required sections and their record sizes.
    auto need = [&](uint32_t id, size_t record, const SectionInfo*& out) -> Status {
        out = find(id, tree);
        if (!out) return {ErrorCode::kCorrupt, who + "required section " + sectionName(id) + " is missing"};
        if (out->size % record)
            return {ErrorCode::kCorrupt, who + "section " + sectionName(id) + " size " + num(out->size) +
                                             " is not a multiple of " + num(record) + " bytes"};
        return Status::ok();
    };
    const SectionInfo *treeSec, *gst, *hdir, *hdat, *palt;
    QS_RETURN_IF_ERROR(need(kSectionTree, sizeof(layout::Node), treeSec));
    QS_RETURN_IF_ERROR(need(kSectionGstacks, sizeof(layout::Interval), gst));
    QS_RETURN_IF_ERROR(need(kSectionHfDirectory, sizeof(layout::HeightfieldRecord), hdir));
    QS_RETURN_IF_ERROR(need(kSectionHfData, 4, hdat));
    QS_RETURN_IF_ERROR(need(kSectionPalette, 4, palt));
    const uint8_t* base = c.file.data();
    QuadStackSections sec;
    sec.nodes = {reinterpret_cast<const layout::Node*>(base + treeSec->offset),
                 size_t(treeSec->size / sizeof(layout::Node))};
    sec.intervals = {reinterpret_cast<const layout::Interval*>(base + gst->offset),
                     size_t(gst->size / sizeof(layout::Interval))};
    sec.heightfields = {reinterpret_cast<const layout::HeightfieldRecord*>(base + hdir->offset),
                        size_t(hdir->size / sizeof(layout::HeightfieldRecord))};
    sec.heightfieldData = c.bytes(*hdat);
    sec.palette = {reinterpret_cast<const uint32_t*>(base + palt->offset), size_t(palt->size / 4)};
    if (const SectionInfo* mips = find(kSectionMipmaps, tree)) sec.mipmaps = {base + mips->offset, size_t(mips->size)};
    if (!(fi.features & kFeatureCodec5))
        for (size_t i = 0; i + 1 < sec.heightfields.size(); ++i)
            if (sec.heightfields[i].codec == uint8_t(layout::HfCodec::kRice))
                return err(ErrorCode::kCorrupt, who + "heightfield record " + num(i) + " at offset " +
                                                    num(hdir->offset + 16 * i) +
                                                    " has Codec 5 (rice), which needs FEAT bit Codec_5");
    // Codec_6 (spec §15.4): records of codec 6 are transcoded here, before the structure
    // is checked, into the codecs that sample in place; the domains they state are checked
    // against their owners' rectangles after it.
    // What the tree's arrays point into: the file (or its image), and the buffers of a
    // compressed HDAT and BDAT, each let go once the arrays no longer point there.
    struct TreeBacking {
        std::shared_ptr<const void> file;
        std::shared_ptr<const std::vector<uint8_t>> hdat, bdat;
    };
    auto holder = std::make_shared<TreeBacking>(TreeBacking{std::move(backing), c.separateOf(*hdat), nullptr});
    backing = holder;
    std::vector<StatedDomain> stated;
    const auto first6 = std::find_if(sec.heightfields.begin(), sec.heightfields.end(),
                                     [](const layout::HeightfieldRecord& r) { return r.codec == kCodec6; });
    if (first6 != sec.heightfields.end()) {
        const size_t i = size_t(first6 - sec.heightfields.begin());
        if (!(fi.features & kFeatureCodec6))
            return err(ErrorCode::kCorrupt, who + "heightfield record " + num(i) + " at offset " +
                                                num(hdir->offset + 16 * i) +
                                                " has Codec 6, which needs FEAT bit Codec_6");
        // Offsets first (the structural checks come later, on the transcoded records).
        for (size_t k = 0; k + 1 < sec.heightfields.size(); ++k)
            if (sec.heightfields[k].offset > sec.heightfields[k + 1].offset ||
                sec.heightfields[k + 1].offset > sec.heightfieldData.size() || sec.heightfields[0].offset != 0)
                return err(ErrorCode::kCorrupt, who + "heightfield record " + num(k) + " at offset " +
                                                    num(hdir->offset + 16 * k) +
                                                    ": payload offsets are not ascending from 0 within HDAT");
        try {
            if (Status st = transcodeCodec6(sec, backing, hdir->offset, c.dims, stated); !st) return st.withContext(who);
            holder->hdat.reset();  // the transcoded payloads are owned
        } catch (const std::bad_alloc&) {
            return err(ErrorCode::kOutOfMemory, who + "out of memory while transcoding codec 6 heightfields");
        }
    }

    // Brick_Intervals (spec §15.3): BDIR and BDAT of this tree exactly when FEAT declares the
    // feature; brick intervals without them are caught by the structural checks.
    {
        const SectionInfo* bdir = find(kSectionBrickDirectory, tree);
        const SectionInfo* bdat = find(kSectionBrickData, tree);
        const bool declared = fi.features & kFeatureBricks;
        if (!declared && (bdir || bdat))
            return err(ErrorCode::kCorrupt, who + "section " +
                                                sectionName(bdir ? kSectionBrickDirectory : kSectionBrickData) +
                                                " needs FEAT bit Brick_Intervals");
        if (bdir || bdat) {
            if (!bdir || !bdat)
                return err(ErrorCode::kCorrupt, who + "section " + std::string(bdir ? "BDAT" : "BDIR") +
                                                    " is missing beside " + (bdir ? "BDIR" : "BDAT"));
            if (bdir->size % sizeof(layout::BrickRecord) || bdir->size < 2 * sizeof(layout::BrickRecord))
                return err(ErrorCode::kCorrupt, who + "section BDIR size " + num(bdir->size) +
                                                    " is not a multiple of 16 bytes holding a brick and the sentinel");
            sec.bricks = {reinterpret_cast<const layout::BrickRecord*>(base + bdir->offset),
                          size_t(bdir->size / sizeof(layout::BrickRecord))};
            sec.brickData = c.bytes(*bdat);
            holder->bdat = c.separateOf(*bdat);
        }
    }

    // Step 11: structure (everything a query relies on for memory safety).
    const AttrType type = fi.variables.empty() ? c.type : fi.variables[variable].type;
    const std::optional<uint32_t> nodata = fi.variables.empty() ? c.nodata : fi.variables[variable].nodata;
    VolumeDesc desc{c.dims, type, nodata};
    QuadStack q = QuadStack::fromSections(desc, sec, std::move(backing));
    if (Status st = validateStructure(q, opt.maxNodes); !st) return st.withContext(who);
    // Bricks in their storage form (spec §15.5) become the block codes the builder writes.
    // In a compressed BDAT every whole-byte packed brick is taken for one (a packed brick
    // whose values need all of its 8, 16 or 32 bits looks the same).
    bool bdatCompressed = false;
    if (const SectionInfo* bdat = find(kSectionBrickData, tree); bdat && !c.stored.empty())
        bdatCompressed = c.stored[size_t(bdat - c.info.sections.data())].flags & kSectionFlagCompressed;
    if (Status st = transcodeStoredBricks(q, bdatCompressed); !st) return st.withContext(who);
    if (holder->bdat && q.sections().brickData.data() != holder->bdat->data()) holder->bdat.reset();
    if (!stated.empty()) {
        const std::vector<layout::Rect> domains = heightfieldDomains(q);
        for (const StatedDomain& s : stated)
            if (domains[s.record].w && (domains[s.record].w != s.w || domains[s.record].h != s.h))
                return err(ErrorCode::kCorrupt, who + "heightfield record " + num(s.record) + " at offset " +
                                                    num(hdir->offset + 16 * s.record) + " (codec 6) states " +
                                                    num(s.w) + "x" + num(s.h) + ", its owner's rectangle is " +
                                                    num(domains[s.record].w) + "x" + num(domains[s.record].h));
    }
    // Step 12, the tree's part: the layout of MIPS (mipmaps.md "Validation", O(records x
    // levels); texel values are left to full validation), then ATTR. A file of a newer
    // minor version may append fields to ATTR (and GEOR), which this reader skips.
    if (!sec.mipmaps.empty()) {
        auto mips = MipmapView::open(q);
        if (!mips) return mips.status().withContext(who);
    }
    const bool newerMinor = fi.minor > kFormatMinor;
    if (const SectionInfo* a = find(kSectionAttributes, tree)) {
        AttributeTable t;
        if (Status st = decodeAttributes(c.file.subspan(size_t(a->offset), size_t(a->size)), a->offset, type,
                                         newerMinor, t);
            !st)
            return st.withContext(who);
        q.setAttributes(std::move(t));
    }
    return q;
}

Status io_detail::loadShared(const Container& c, std::vector<QuadStack>& trees) {
    const uint8_t* base = c.file.data();
    const bool newerMinor = c.info.minor > kFormatMinor;
    auto find = [&](uint32_t id) -> const SectionInfo* {
        for (const auto& s : c.info.sections)
            if (s.id == id && s.tree == 0) return &s;
        return nullptr;
    };
    std::optional<Georeference> geo;
    if (const SectionInfo* g = find(kSectionGeoref)) {
        Georeference r;
        QS_RETURN_IF_ERROR(decodeGeoref(c.file.subspan(size_t(g->offset), size_t(g->size)), g->offset, newerMinor, r));
        geo = std::move(r);
    }
    std::string meta;
    if (const SectionInfo* m = find(kSectionMetadata))
        meta.assign(reinterpret_cast<const char*>(base + m->offset), size_t(m->size));
    for (QuadStack& q : trees) {
        q.setGeoref(geo);
        q.setMetadata(meta);
    }
    return Status::ok();
}

std::string io_detail::variableContext(const FileInfo& fi, uint32_t variable) {
    if (fi.variables.empty()) return {};
    return "variable '" + fi.variables[variable].name + "' (Tree_Index " + num(fi.variables[variable].tree) + "): ";
}

Status io_detail::validateTree(const QuadStack& q, const std::string& who, unsigned threads, uint64_t maxWorkPerByte) {
    if (Status st = validateInvariant(q, threads, maxWorkPerByte); !st) return st.withContext(who);
    if (!q.sections().mipmaps.empty())
        if (Status st = verifyMipmaps(q); !st) return st.withContext(who);
    return Status::ok();
}

Expected<std::vector<QuadStack>> io_detail::loadVariables(const Container& c, const ReadOptions& opt,
                                                          std::shared_ptr<const void> backing) {
    std::vector<QuadStack> trees;
    const uint32_t count = uint32_t(std::max<size_t>(1, c.info.variables.size()));
    bool bricks = false;
    for (uint32_t v = 0; v < count; ++v) {
        QS_ASSIGN_OR_RETURN(QuadStack q, loadTree(c, v, opt, backing));
        bricks |= !q.sections().bricks.empty();
        trees.push_back(std::move(q));
    }
    if ((c.info.features & kFeatureBricks) && !bricks)
        return Status(ErrorCode::kCorrupt, "FEAT declares Brick_Intervals but no tree has sections BDIR and BDAT");
    QS_RETURN_IF_ERROR(loadShared(c, trees));
    if (opt.checkInvariant)
        for (uint32_t v = 0; v < count; ++v)
            QS_RETURN_IF_ERROR(validateTree(trees[v], variableContext(c.info, v), 0, opt.maxValidationWorkPerByte));
    return trees;
}

Expected<QuadStack> io_detail::parse(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
                                     std::shared_ptr<const void> backing) {
    QS_ASSIGN_OR_RETURN(Container c, parseContainer(file, opt));
    uint32_t variable = 0;
    if (!opt.variable.empty()) {
        const auto& vars = c.info.variables;
        auto it = std::find_if(vars.begin(), vars.end(), [&](const VariableInfo& v) { return v.name == opt.variable; });
        if (it == vars.end()) {
            std::string names;
            for (const auto& v : vars) names += (names.empty() ? "" : ", ") + v.name;
            return Status(ErrorCode::kNotFound, "no variable '" + opt.variable + "' in the file (" +
                                                    (names.empty() ? "it holds one unnamed variable" : "it holds " + names) +
                                                    ")");
        }
        variable = uint32_t(it - vars.begin());
    }
    // Every tree is checked (a file is valid only when each variable is); the one asked
    // for is returned.
    QS_ASSIGN_OR_RETURN(std::vector<QuadStack> trees, loadVariables(c, opt, c.owned ? c.owned : backing));
    QuadStack chosen = std::move(trees[variable]);
    if (info) {
        *info = std::move(c.info);
        if (!c.stored.empty()) info->sections = std::move(c.stored);
    }
    return chosen;
}

io_detail::FileBytes io_detail::alignedBytes(std::span<const uint8_t> bytes, std::shared_ptr<const void> keepAlive) {
    if (keepAlive && reinterpret_cast<uintptr_t>(bytes.data()) % 8 == 0) return {bytes, std::move(keepAlive)};
    auto copy = std::make_shared<std::vector<uint64_t>>((bytes.size() + 7) / 8);
    if (!bytes.empty()) std::memcpy(copy->data(), bytes.data(), bytes.size());
    return {std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(copy->data()), bytes.size()), std::move(copy)};
}

Expected<QuadStack> readMemory(std::span<const uint8_t> bytes, const ReadOptions& options, FileInfo* info,
                               std::shared_ptr<const void> keepAlive) {
    FileBytes f = alignedBytes(bytes, std::move(keepAlive));
    return parse(f.bytes, options, info, std::move(f.backing));
}

}  // namespace qs
