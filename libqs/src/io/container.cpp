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
#include "qs/mipmap.h"

namespace qs {

using detail::ByteReader;
using detail::ByteWriter;
using namespace io_detail;

bool io_detail::isKnown(uint32_t id) {
    return id == kSectionTree || id == kSectionGstacks || id == kSectionHfDirectory || id == kSectionHfData ||
           id == kSectionPalette || id == kSectionMipmaps || id == kSectionAttributes || id == kSectionGeoref ||
           id == kSectionMetadata || id == kSectionFeatures || id == kSectionBrickDirectory || id == kSectionBrickData;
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

Expected<std::vector<uint8_t>> serialize(const QuadStack& q, const WriteOptions& options) {
    // What the reader would reject is refused before a byte is produced (qs::checkWritable,
    // the same checks the load steps below make).
    QS_RETURN_IF_ERROR(checkWritable(q));
    const auto& sec = q.sections();
    if (sec.nodes.empty() || sec.heightfields.empty())
        return Status(ErrorCode::kInvalidArgument, "cannot serialise an empty QuadStack");
    QS_ASSIGN_OR_RETURN(std::vector<PendingSection> sections, encodeSections(q, options));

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
    const Dims& d = q.dims();
    w.bytes(kMagic, 8);
    w.u16(kFormatMajor);
    // Format 1.1 only where a 1.1 feature is used (encodeSections adds FEAT then).
    w.u16(requiredFeatures(q) ? kFormatMinorFeatures : kFormatMinor);
    w.u32(q.nodata() ? kHeaderFlagNodata : 0);
    w.u32(d.w);
    w.u32(d.h);
    w.u32(d.d);
    w.u8(uint8_t(q.type()));
    w.u8(0), w.u8(0), w.u8(0);
    w.u32(q.nodata().value_or(0));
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

// The reading procedure of format-spec/quadstack-format.md §11.1: the steps run in the
// order of the spec, so a file with one defect gives the error code the spec names.
Expected<QuadStack> io_detail::parse(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
                          std::shared_ptr<const void> backing) {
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
    std::set<uint32_t> ids;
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
        if (!ids.insert(s.id).second) return err(ErrorCode::kCorrupt, where + ": duplicate Section_Id");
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

    // Step 9: the required sections and their record sizes.
    auto find = [&](uint32_t id) -> const SectionInfo* {
        for (const auto& s : fi.sections)
            if (s.id == id) return &s;
        return nullptr;
    };
    auto need = [&](uint32_t id, size_t record, const SectionInfo*& out) -> Status {
        out = find(id);
        if (!out) return {ErrorCode::kCorrupt, "required section " + sectionName(id) + " is missing"};
        if (out->size % record)
            return {ErrorCode::kCorrupt, "section " + sectionName(id) + " size " + num(out->size) +
                                             " is not a multiple of " + num(record) + " bytes"};
        return Status::ok();
    };
    const SectionInfo *tree, *gst, *hdir, *hdat, *palt;
    QS_RETURN_IF_ERROR(need(kSectionTree, sizeof(layout::Node), tree));
    QS_RETURN_IF_ERROR(need(kSectionGstacks, sizeof(layout::Interval), gst));
    QS_RETURN_IF_ERROR(need(kSectionHfDirectory, sizeof(layout::HeightfieldRecord), hdir));
    QS_RETURN_IF_ERROR(need(kSectionHfData, 4, hdat));
    QS_RETURN_IF_ERROR(need(kSectionPalette, 4, palt));
    const uint8_t* base = file.data();
    QuadStackSections sec;
    sec.nodes = {reinterpret_cast<const layout::Node*>(base + tree->offset), size_t(tree->size / sizeof(layout::Node))};
    sec.intervals = {reinterpret_cast<const layout::Interval*>(base + gst->offset),
                     size_t(gst->size / sizeof(layout::Interval))};
    sec.heightfields = {reinterpret_cast<const layout::HeightfieldRecord*>(base + hdir->offset),
                        size_t(hdir->size / sizeof(layout::HeightfieldRecord))};
    sec.heightfieldData = {base + hdat->offset, size_t(hdat->size)};
    sec.palette = {reinterpret_cast<const uint32_t*>(base + palt->offset), size_t(palt->size / 4)};
    if (const SectionInfo* mips = find(kSectionMipmaps)) sec.mipmaps = {base + mips->offset, size_t(mips->size)};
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
    if (!(fi.features & kFeatureCodec5))
        for (size_t i = 0; i + 1 < sec.heightfields.size(); ++i)
            if (sec.heightfields[i].codec == uint8_t(layout::HfCodec::kRice))
                return err(ErrorCode::kCorrupt, "heightfield record " + num(i) + " at offset " +
                                                    num(hdir->offset + 16 * i) +
                                                    " has Codec 5 (rice), which needs FEAT bit Codec_5");

    // Brick_Intervals (spec §15.2): BDIR and BDAT exactly when FEAT declares the feature;
    // brick intervals without them are caught by the structural checks.
    {
        const SectionInfo* bdir = find(kSectionBrickDirectory);
        const SectionInfo* bdat = find(kSectionBrickData);
        const bool declared = fi.features & kFeatureBricks;
        if (!declared && (bdir || bdat))
            return err(ErrorCode::kCorrupt, "section " + sectionName(bdir ? kSectionBrickDirectory : kSectionBrickData) +
                                                " needs FEAT bit Brick_Intervals");
        if (declared) {
            if (!bdir || !bdat)
                return err(ErrorCode::kCorrupt, std::string("FEAT declares Brick_Intervals but section ") +
                                                    (bdir ? "BDAT" : "BDIR") + " is missing");
            if (bdir->size % sizeof(layout::BrickRecord) || bdir->size < 2 * sizeof(layout::BrickRecord))
                return err(ErrorCode::kCorrupt, "section BDIR size " + num(bdir->size) +
                                                    " is not a multiple of 16 bytes holding a brick and the sentinel");
            sec.bricks = {reinterpret_cast<const layout::BrickRecord*>(base + bdir->offset),
                          size_t(bdir->size / sizeof(layout::BrickRecord))};
            sec.brickData = {base + bdat->offset, size_t(bdat->size)};
        }
    }

    // Step 10: structure (everything a query relies on for memory safety).
    VolumeDesc desc{dims, AttrType(type), hasNodata ? std::optional<uint32_t>(nodata) : std::nullopt};
    QuadStack q = QuadStack::fromSections(desc, sec, std::move(backing));
    QS_RETURN_IF_ERROR(validateStructure(q, opt.maxNodes));
    // Step 11: the optional sections this reader knows: the layout of MIPS (mipmaps.md
    // "Validation", O(records x levels); texel values are left to full validation), then
    // ATTR and GEOR. A file of a newer minor version may append fields to ATTR and GEOR,
    // which this reader skips.
    if (!sec.mipmaps.empty()) {
        auto mips = MipmapView::open(q);
        if (!mips) return mips.status();
    }
    const bool newerMinor = minor > kFormatMinor;
    if (const SectionInfo* a = find(kSectionAttributes)) {
        AttributeTable t;
        QS_RETURN_IF_ERROR(decodeAttributes(file.subspan(size_t(a->offset), size_t(a->size)), a->offset,
                                            AttrType(type), newerMinor, t));
        q.setAttributes(std::move(t));
    }
    if (const SectionInfo* g = find(kSectionGeoref)) {
        Georeference geo;
        QS_RETURN_IF_ERROR(decodeGeoref(file.subspan(size_t(g->offset), size_t(g->size)), g->offset, newerMinor, geo));
        q.setGeoref(std::move(geo));
    }
    if (const SectionInfo* m = find(kSectionMetadata))
        q.setMetadata(std::string(reinterpret_cast<const char*>(base + m->offset), size_t(m->size)));
    // Step 12 (full validation): the invariant at every column, then every MIPS texel.
    if (opt.checkInvariant) {
        QS_RETURN_IF_ERROR(validateInvariant(q, 0, opt.maxValidationWorkPerByte));
        if (!sec.mipmaps.empty()) QS_RETURN_IF_ERROR(verifyMipmaps(q));
    }
    if (info) *info = std::move(fi);
    return q;
}


Expected<QuadStack> readMemory(std::span<const uint8_t> bytes, const ReadOptions& options, FileInfo* info,
                               std::shared_ptr<const void> keepAlive) {
    if (keepAlive && reinterpret_cast<uintptr_t>(bytes.data()) % 8 == 0)
        return parse(bytes, options, info, std::move(keepAlive));
    auto copy = std::make_shared<std::vector<uint64_t>>((bytes.size() + 7) / 8);
    if (!bytes.empty()) std::memcpy(copy->data(), bytes.data(), bytes.size());
    std::span<const uint8_t> view(reinterpret_cast<const uint8_t*>(copy->data()), bytes.size());
    return parse(view, options, info, std::move(copy));
}

}  // namespace qs
