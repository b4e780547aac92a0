// The .qs file format, version 1.0 (format-spec/quadstack-format.md).
#include "qs/io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>

#include "qs/detail/bytes.h"
#include "qs/mipmap.h"

namespace qs {

using detail::ByteReader;
using detail::ByteWriter;

namespace {

constexpr uint32_t kHeaderFlagNodata = 1u;
// Header_Flags and Section_Flags: bits 0..15 are defined or unused (a reader ignores an
// unused bit, so a minor version may give it a meaning old readers can skip); bits
// 16..31 are reserved and must be zero.
constexpr uint32_t kReservedFlagBits = 0xFFFF0000u;
constexpr uint32_t kMaxSections = 1024;

uint64_t align64(uint64_t v) { return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

std::string errnoText() { return std::strerror(errno); }

bool isKnown(uint32_t id) {
    return id == kSectionTree || id == kSectionGstacks || id == kSectionHfDirectory || id == kSectionHfData ||
           id == kSectionPalette || id == kSectionMipmaps || id == kSectionAttributes || id == kSectionGeoref ||
           id == kSectionMetadata;
}

template <typename T>
std::vector<uint8_t> bytesOf(std::span<const T> s) {
    const auto* p = reinterpret_cast<const uint8_t*>(s.data());
    return std::vector<uint8_t>(p, p + s.size_bytes());
}

std::vector<uint8_t> encodeAttributes(const AttributeTable& table) {
    std::vector<uint8_t> out;
    ByteWriter w(out);
    w.u32(uint32_t(table.size()));
    for (const AttributeInfo& e : table.entries()) {
        w.u32(e.value);
        w.bytes(e.rgba.data(), 4);
        w.string(e.name);
        w.u32(uint32_t(e.properties.size()));
        for (const auto& [k, v] : e.properties) {
            w.string(k);
            w.string(v);
        }
    }
    return out;
}

// allowTrailing: the file is of a newer minor version, which may append fields.
Status decodeAttributes(std::span<const uint8_t> bytes, uint64_t offset, AttrType type, bool allowTrailing,
                        AttributeTable& table) {
    ByteReader r(bytes, "section ATTR", offset);
    uint32_t count = 0;
    QS_RETURN_IF_ERROR(r.u32(count, "Entry_Count"));
    // Each entry takes at least 16 bytes: a hostile count cannot allocate unboundedly.
    if (uint64_t(count) * 16 > r.remaining()) return r.error("Entry_Count", std::to_string(count) + " entries cannot fit");
    std::vector<AttributeInfo> entries;
    for (uint32_t i = 0; i < count; ++i) {
        AttributeInfo e;
        QS_RETURN_IF_ERROR(r.u32(e.value, "Value"));
        if (e.value > attrMaxValue(type))
            return r.error("Value", "value " + std::to_string(e.value) + " does not fit the attribute type");
        for (auto& c : e.rgba) QS_RETURN_IF_ERROR(r.u8(c, "RGBA"));
        QS_RETURN_IF_ERROR(r.string(e.name, "Name"));
        uint32_t props = 0;
        QS_RETURN_IF_ERROR(r.u32(props, "Property_Count"));
        if (uint64_t(props) * 8 > r.remaining())
            return r.error("Property_Count", std::to_string(props) + " properties cannot fit");
        for (uint32_t p = 0; p < props; ++p) {
            std::string k, v;
            QS_RETURN_IF_ERROR(r.string(k, "Property_Key"));
            QS_RETURN_IF_ERROR(r.string(v, "Property_Value"));
            e.properties.emplace_back(std::move(k), std::move(v));
        }
        if (!entries.empty() && e.value <= entries.back().value)
            return r.error("Value", "entries are not strictly ascending by value");
        entries.push_back(std::move(e));
    }
    if (r.remaining() && !allowTrailing) return r.error("end", std::to_string(r.remaining()) + " trailing bytes");
    table = AttributeTable(std::move(entries));
    return Status::ok();
}

std::vector<uint8_t> encodeGeoref(const Georeference& g) {
    std::vector<uint8_t> out;
    ByteWriter w(out);
    for (double v : g.voxelToCrs) w.f64(v);
    w.u32(g.epsg);
    w.u8(uint8_t(g.vertical));
    w.u8(0), w.u8(0), w.u8(0);
    w.string(g.wkt);
    w.string(g.verticalDatum);
    w.string(g.linearUnit);
    return out;
}

Status decodeGeoref(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing, Georeference& g) {
    ByteReader r(bytes, "section GEOR", offset);
    for (double& v : g.voxelToCrs) QS_RETURN_IF_ERROR(r.f64(v, "Voxel_To_Crs"));
    for (double v : g.voxelToCrs)
        if (!std::isfinite(v)) return Status(ErrorCode::kCorrupt, "section GEOR: Voxel_To_Crs has a non-finite entry");
    if (g.voxelToCrs[12] != 0 || g.voxelToCrs[13] != 0 || g.voxelToCrs[14] != 0 || g.voxelToCrs[15] != 1)
        return Status(ErrorCode::kCorrupt, "section GEOR: the last row of Voxel_To_Crs is not (0, 0, 0, 1)");
    QS_RETURN_IF_ERROR(r.u32(g.epsg, "Epsg_Code"));
    uint8_t vertical = 0, reserved[3];
    QS_RETURN_IF_ERROR(r.u8(vertical, "Vertical_Axis"));
    for (auto& b : reserved) QS_RETURN_IF_ERROR(r.u8(b, "Reserved"));
    if (vertical > 1) return r.error("Vertical_Axis", "value " + std::to_string(vertical) + " (expected 0 or 1)");
    if (reserved[0] | reserved[1] | reserved[2]) return r.error("Reserved", "reserved bytes are not zero");
    g.vertical = VerticalAxis(vertical);
    QS_RETURN_IF_ERROR(r.string(g.wkt, "Wkt"));
    QS_RETURN_IF_ERROR(r.string(g.verticalDatum, "Vertical_Datum"));
    QS_RETURN_IF_ERROR(r.string(g.linearUnit, "Linear_Unit"));
    if (r.remaining() && !allowTrailing) return r.error("end", std::to_string(r.remaining()) + " trailing bytes");
    return Status::ok();
}

// Header_Checksum: XXH64 (seed 0) of header bytes [0, 56) followed by the directory
// [64, dirEnd); the checksum field itself is not covered.
uint64_t headerChecksum64(const uint8_t* file, uint64_t dirEnd) {
    std::vector<uint8_t> covered(file, file + 56);  // at most 56 + 1024 * 32 bytes
    covered.insert(covered.end(), file + kHeaderSize, file + dirEnd);
    return XXH64(covered.data(), covered.size(), 0);
}

struct Mapping {
    void* addr = nullptr;
    size_t size = 0;
    ~Mapping() {
        if (addr && size) munmap(addr, size);
    }
};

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

Expected<std::vector<uint8_t>> serialize(const QuadStack& q, const WriteOptions& options) {
    const auto& sec = q.sections();
    if (sec.nodes.empty() || sec.heightfields.empty())
        return Status(ErrorCode::kInvalidArgument, "cannot serialise an empty QuadStack");
    struct Pending {
        uint32_t id;
        uint32_t flags;
        std::vector<uint8_t> bytes;
    };
    std::vector<Pending> sections;
    sections.push_back({kSectionTree, kSectionFlagRequired, bytesOf(sec.nodes)});
    sections.push_back({kSectionGstacks, kSectionFlagRequired, bytesOf(sec.intervals)});
    sections.push_back({kSectionHfDirectory, kSectionFlagRequired, bytesOf(sec.heightfields)});
    sections.push_back({kSectionHfData, kSectionFlagRequired, bytesOf(sec.heightfieldData)});
    sections.push_back({kSectionPalette, kSectionFlagRequired, bytesOf(sec.palette)});
    if (options.writeMipmaps && !sec.mipmaps.empty()) sections.push_back({kSectionMipmaps, 0, bytesOf(sec.mipmaps)});
    if (!q.attributes().empty()) sections.push_back({kSectionAttributes, 0, encodeAttributes(q.attributes())});
    if (q.georef()) sections.push_back({kSectionGeoref, 0, encodeGeoref(*q.georef())});
    if (!q.metadata().empty()) {
        const std::string& m = q.metadata();
        sections.push_back({kSectionMetadata, 0, std::vector<uint8_t>(m.begin(), m.end())});
    }
    for (const auto& e : options.extraSections) {
        if (isKnown(e.id)) return Status(ErrorCode::kInvalidArgument, "extra section " + sectionName(e.id) + " is a known id");
        sections.push_back({e.id, e.flags, e.bytes});
    }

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
    w.u16(kFormatMinor);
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

Status writeFileAtomic(const std::string& path, std::span<const uint8_t> bytes) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0) return {ErrorCode::kIoError, "cannot create a temporary file in '" + dir.string() + "': " + errnoText()};
    auto fail = [&](const std::string& what) {
        const std::string msg = what + " '" + std::string(name.data()) + "': " + errnoText();
        ::close(fd);
        ::unlink(name.data());
        return Status(ErrorCode::kIoError, msg);
    };
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, std::min<size_t>(bytes.size() - done, 1 << 30));
        if (n < 0) {
            if (errno == EINTR) continue;
            return fail("cannot write");
        }
        done += size_t(n);
    }
    if (::fchmod(fd, 0644) != 0) return fail("cannot set permissions of");
    if (::fsync(fd) != 0) return fail("cannot fsync");
    if (::close(fd) != 0) {
        ::unlink(name.data());
        return {ErrorCode::kIoError, "cannot close '" + std::string(name.data()) + "': " + errnoText()};
    }
    if (::rename(name.data(), path.c_str()) != 0) {
        const std::string msg = "cannot rename '" + std::string(name.data()) + "' to '" + path + "': " + errnoText();
        ::unlink(name.data());
        return {ErrorCode::kIoError, msg};
    }
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
    return Status::ok();
}

Status writeFile(const QuadStack& q, const std::string& path, const WriteOptions& options) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize(q, options));
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

namespace {

std::string num(uint64_t v) { return std::to_string(v); }

// The reading procedure of format-spec/quadstack-format.md §11.1: the steps run in the
// order of the spec, so a file with one defect gives the error code the spec names.
Expected<QuadStack> parse(std::span<const uint8_t> file, const ReadOptions& opt, FileInfo* info,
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
    if (hasNodata && nodata > attrMaxValue(AttrType(type)))
        return err(ErrorCode::kCorrupt, "header field Nodata_Value at offset 32 is " + num(nodata) +
                                            ", which does not fit the attribute type");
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
        QS_RETURN_IF_ERROR(validateInvariant(q));
        if (!sec.mipmaps.empty()) QS_RETURN_IF_ERROR(verifyMipmaps(q));
    }
    if (info) *info = std::move(fi);
    return q;
}

}  // namespace

Expected<QuadStack> readMemory(std::span<const uint8_t> bytes, const ReadOptions& options, FileInfo* info,
                               std::shared_ptr<const void> keepAlive) {
    if (keepAlive && reinterpret_cast<uintptr_t>(bytes.data()) % 8 == 0)
        return parse(bytes, options, info, std::move(keepAlive));
    auto copy = std::make_shared<std::vector<uint64_t>>((bytes.size() + 7) / 8);
    if (!bytes.empty()) std::memcpy(copy->data(), bytes.data(), bytes.size());
    std::span<const uint8_t> view(reinterpret_cast<const uint8_t*>(copy->data()), bytes.size());
    return parse(view, options, info, std::move(copy));
}

Expected<QuadStack> readFile(const std::string& path, const ReadOptions& options, FileInfo* info) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status(ErrorCode::kIoError, "cannot open '" + path + "': " + errnoText());
    struct stat sb;
    if (::fstat(fd, &sb) != 0) {
        const std::string e = errnoText();
        ::close(fd);
        return Status(ErrorCode::kIoError, "cannot stat '" + path + "': " + e);
    }
    if (!S_ISREG(sb.st_mode)) {
        ::close(fd);
        return Status(ErrorCode::kIoError, "'" + path + "' is not a regular file");
    }
    auto map = std::make_shared<Mapping>();
    map->size = size_t(sb.st_size);
    if (map->size > 0) {
        void* p = ::mmap(nullptr, map->size, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED) {
            const std::string e = errnoText();
            ::close(fd);
            map->size = 0;
            return Status(ErrorCode::kIoError, "cannot map '" + path + "': " + e);
        }
        map->addr = p;
    }
    ::close(fd);
    std::span<const uint8_t> bytes(static_cast<const uint8_t*>(map->addr), map->size);
    auto q = parse(bytes, options, info, map);
    if (!q) return q.status().withContext("'" + path + "': ");
    return q;
}

}  // namespace qs
