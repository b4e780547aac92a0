// Section codecs of the .qs format (format-spec/quadstack-format.md): the bytes of each
// section of a QuadStack on its way out, and the decoders of the optional ATTR and GEOR
// sections on the way in. The container around them is container.cpp.
#include <algorithm>
#include <cmath>
#include <string>

#include "container.h"
#include "qs/detail/bytes.h"

namespace qs::io_detail {

using detail::ByteReader;
using detail::ByteWriter;

namespace {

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

}  // namespace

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
        {
            // The writer's check (qs::checkAttributeTable), entry by entry so that the
            // message names the entry's offset.
            AttributeTable one;
            one.set(AttributeInfo{e.value, {}, {}, {}});
            if (Status c = checkAttributeTable(one, type); !c) return r.error("Value", c.message());
        }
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

Status decodeGeoref(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing, Georeference& g) {
    ByteReader r(bytes, "section GEOR", offset);
    for (double& v : g.voxelToCrs) QS_RETURN_IF_ERROR(r.f64(v, "Voxel_To_Crs"));
    // The writer's check (qs::checkGeoref): every entry finite, last row (0, 0, 0, 1).
    if (Status c = checkGeoref(g); !c) return Status(ErrorCode::kCorrupt, "section GEOR: " + c.message());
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

void encodeTreeSections(const QuadStack& q, uint32_t tree, std::vector<PendingSection>& out) {
    const auto& sec = q.sections();
    const uint32_t flags = kSectionFlagRequired | tree << kTreeIndexShift;
    out.push_back({kSectionTree, flags, bytesOf(sec.nodes)});
    out.push_back({kSectionGstacks, flags, bytesOf(sec.intervals)});
    out.push_back({kSectionHfDirectory, flags, bytesOf(sec.heightfields)});
    out.push_back({kSectionHfData, flags, bytesOf(sec.heightfieldData)});
    out.push_back({kSectionPalette, flags, bytesOf(sec.palette)});
}

void encodeTreeOptional(const QuadStack& q, uint32_t tree, const WriteOptions& options,
                        std::vector<PendingSection>& out) {
    const auto& sec = q.sections();
    // Brick_Intervals (spec §15.3): the tree's brick directory and data, required, right
    // after FEAT (or after the previous tree's sections).
    if (!sec.bricks.empty()) {
        const uint32_t flags = kSectionFlagRequired | tree << kTreeIndexShift;
        out.push_back({kSectionBrickDirectory, flags, bytesOf(sec.bricks)});
        out.push_back({kSectionBrickData, flags, bytesOf(sec.brickData)});
    }
    if (options.writeMipmaps && !sec.mipmaps.empty())
        out.push_back({kSectionMipmaps, tree << kTreeIndexShift, bytesOf(sec.mipmaps)});
    if (!q.attributes().empty())
        out.push_back({kSectionAttributes, tree << kTreeIndexShift, encodeAttributes(q.attributes())});
}

Status encodeShared(const std::optional<Georeference>& georef, const std::string& metadata,
                    const WriteOptions& options, std::vector<PendingSection>& out) {
    if (georef) out.push_back({kSectionGeoref, 0, encodeGeoref(*georef)});
    if (!metadata.empty()) out.push_back({kSectionMetadata, 0, std::vector<uint8_t>(metadata.begin(), metadata.end())});
    for (const auto& e : options.extraSections) {
        if (isKnown(e.id)) return Status(ErrorCode::kInvalidArgument, "extra section " + sectionName(e.id) + " is a known id");
        out.push_back({e.id, e.flags, e.bytes});
    }
    return Status::ok();
}

PendingSection encodeFeatures(uint64_t features) {
    std::vector<uint8_t> feat(kFeatureSectionSize, 0);
    for (int i = 0; i < 8; ++i) feat[size_t(i)] = uint8_t(features >> (8 * i));
    return {kSectionFeatures, kSectionFlagRequired, std::move(feat)};
}

Status compactSections(std::span<const QuadStack* const> trees, const WriteOptions& options,
                       std::vector<PendingSection>& sections, uint64_t& features) try {
    if (options.storage != WriteOptions::Storage::kCompact) return Status::ok();
    for (PendingSection& s : sections) {
        if (s.id != kSectionHfDirectory || !options.residualHeightfields) continue;
        const uint32_t tree = (s.flags & kTreeIndexMask) >> kTreeIndexShift;
        auto data = std::find_if(sections.begin(), sections.end(), [&](const PendingSection& d) {
            return d.id == kSectionHfData && d.flags == s.flags;
        });
        if (tree >= trees.size() || data == sections.end())
            return Status(ErrorCode::kInvalidArgument, "compact storage: no tree or HDAT for an HDIR section");
        bool any = false;
        QS_RETURN_IF_ERROR(storeCodec6(*trees[tree], options.threads, s.bytes, data->bytes, any));
        if (any) features |= kFeatureCodec6;
    }
    // Bricks in their storage form (whole bytes for the compressor), where compressed.
    struct Original {
        size_t dir, dat;
        std::vector<uint8_t> dirBytes, datBytes;
    };
    std::vector<Original> originals;
    for (size_t i = 0; i < sections.size() && options.compressSections; ++i) {
        if (sections[i].id != kSectionBrickDirectory) continue;
        const uint32_t tree = (sections[i].flags & kTreeIndexMask) >> kTreeIndexShift;
        const auto dat = std::find_if(sections.begin(), sections.end(), [&](const PendingSection& d) {
            return d.id == kSectionBrickData && d.flags == sections[i].flags;
        });
        if (tree >= trees.size() || dat == sections.end())
            return Status(ErrorCode::kInvalidArgument, "compact storage: no tree or BDAT for a BDIR section");
        std::vector<uint8_t> dir, data;
        bool any = false;
        QS_RETURN_IF_ERROR(storeBricks(*trees[tree], options.threads, dir, data, any));
        if (!any) continue;
        originals.push_back({i, size_t(dat - sections.begin()), std::move(sections[i].bytes), std::move(dat->bytes)});
        sections[i].bytes = std::move(dir);
        dat->bytes = std::move(data);
    }
    // Codec_5 only where a record of codec 5 is left.
    bool rice = false;
    for (const PendingSection& s : sections)
        if (s.id == kSectionHfDirectory)
            for (size_t r = 0; r + sizeof(layout::HeightfieldRecord) < s.bytes.size(); r += sizeof(layout::HeightfieldRecord))
                rice |= s.bytes[r] == uint8_t(layout::HfCodec::kRice);
    if (!rice) features &= ~kFeatureCodec5;
    if (options.compressSections && compressSections(sections, options.compressionPreset, options.threads, options.compressionPartBytes))
        features |= kFeatureCompressed;
    // The storage form only where it made the file smaller than the block codes stored
    // plainly; else the block codes again, compressed where that pays.
    for (Original& o : originals) {
        const bool compressed = sections[o.dat].flags & kSectionFlagCompressed;
        if (compressed && sections[o.dat].bytes.size() + sections[o.dir].bytes.size() <
                              o.datBytes.size() + o.dirBytes.size())
            continue;
        std::vector<PendingSection> again{{sections[o.dir].id, sections[o.dir].flags & ~kSectionFlagCompressed, std::move(o.dirBytes)},
                                          {sections[o.dat].id, sections[o.dat].flags & ~kSectionFlagCompressed, std::move(o.datBytes)}};
        if (options.compressSections) compressSections(again, options.compressionPreset, options.threads, options.compressionPartBytes);
        sections[o.dir] = std::move(again[0]);
        sections[o.dat] = std::move(again[1]);
    }
    if (!originals.empty()) {
        bool anyCompressed = false;
        for (const PendingSection& s : sections) anyCompressed |= (s.flags & kSectionFlagCompressed) != 0;
        if (anyCompressed) features |= kFeatureCompressed; else features &= ~kFeatureCompressed;
    }
    return Status::ok();
} catch (const std::bad_alloc&) {
    return Status(ErrorCode::kOutOfMemory, "out of memory while compacting the file's sections");
}

Expected<std::vector<PendingSection>> encodeSections(const QuadStack& q, const WriteOptions& options,
                                                     uint64_t& features) {
    std::vector<PendingSection> sections;
    encodeTreeSections(q, 0, sections);
    encodeTreeOptional(q, 0, options, sections);
    QS_RETURN_IF_ERROR(encodeShared(q.georef(), q.metadata(), options, sections));
    features = requiredFeatures(q);
    const QuadStack* tree = &q;
    QS_RETURN_IF_ERROR(compactSections({&tree, 1}, options, sections, features));
    // Format 1.1 only where a 1.1 feature is used: FEAT right after PALT (spec §15.1).
    if (features) sections.insert(sections.begin() + 5, encodeFeatures(features));
    return sections;
}

// --- VARS (spec §15.2) ------------------------------------------------------------------

namespace {
constexpr uint8_t kVariableFlagNodata = 1u;  // Variable_Flags bit 0; bits 1..7 reserved
constexpr uint64_t kVariableEntryMinBytes = 32;  // fixed fields and two String lengths
}  // namespace

Status checkVariableInfo(const VariableInfo& v) {
    auto bad = [&](const std::string& m) {
        return Status(ErrorCode::kInvalidArgument, "variable '" + v.name + "': " + m);
    };
    if (v.name.empty() || v.name.size() > kMaxVariableNameBytes)
        return bad("Name is " + std::to_string(v.name.size()) + " bytes (expected 1 to " +
                   std::to_string(kMaxVariableNameBytes) + ")");
    if (v.units.size() > kMaxVariableNameBytes)
        return bad("Units is " + std::to_string(v.units.size()) + " bytes (at most " +
                   std::to_string(kMaxVariableNameBytes) + ")");
    if (v.type != AttrType::kU8 && v.type != AttrType::kU16 && v.type != AttrType::kU32)
        return bad("Attribute_Type " + std::to_string(int(v.type)) + " (expected 1, 2 or 4)");
    if (Status n = checkNodata(v.nodata, v.type); !n) return bad("Nodata_Value: " + n.message());
    if (!std::isfinite(v.scaleFactor) || v.scaleFactor == 0)
        return bad("Scale_Factor " + std::to_string(v.scaleFactor) + " (expected finite and not zero)");
    if (!std::isfinite(v.addOffset)) return bad("Add_Offset is not finite");
    return Status::ok();
}

std::vector<uint8_t> encodeVariables(const std::vector<VariableInfo>& vars) {
    std::vector<uint8_t> out;
    ByteWriter w(out);
    w.u32(uint32_t(vars.size()));
    for (size_t k = 0; k < vars.size(); ++k) {
        const VariableInfo& v = vars[k];
        w.u8(uint8_t(k));  // Tree_Index: one tree per variable
        w.u8(uint8_t(v.type));
        w.u8(v.nodata ? kVariableFlagNodata : 0);
        w.u8(0);
        w.u32(v.nodata.value_or(0));
        w.f64(v.scaleFactor);
        w.f64(v.addOffset);
        w.string(v.name);
        w.string(v.units);
    }
    return out;
}

Status decodeVariables(std::span<const uint8_t> bytes, uint64_t offset, bool allowTrailing,
                       std::vector<VariableInfo>& vars) {
    ByteReader r(bytes, "section VARS", offset);
    uint32_t count = 0;
    QS_RETURN_IF_ERROR(r.u32(count, "Variable_Count"));
    if (count == 0 || count > kMaxVariables)
        return r.error("Variable_Count", std::to_string(count) + " (expected 1 to " + std::to_string(kMaxVariables) + ")");
    if (uint64_t(count) * kVariableEntryMinBytes > r.remaining())
        return r.error("Variable_Count", std::to_string(count) + " variables cannot fit");
    vars.clear();
    for (uint32_t k = 0; k < count; ++k) {
        VariableInfo v;
        uint8_t tree = 0, type = 0, flags = 0, reserved = 0;
        uint32_t nodata = 0;
        QS_RETURN_IF_ERROR(r.u8(tree, "Tree_Index"));
        if (tree != k) return r.error("Tree_Index", "variable " + std::to_string(k) + " names tree " +
                                                        std::to_string(tree) + " (expected " + std::to_string(k) + ")");
        QS_RETURN_IF_ERROR(r.u8(type, "Attribute_Type"));
        if (type != 1 && type != 2 && type != 4)
            return r.error("Attribute_Type", std::to_string(type) + " (expected 1, 2 or 4)");
        QS_RETURN_IF_ERROR(r.u8(flags, "Variable_Flags"));
        if (flags & ~kVariableFlagNodata) return r.error("Variable_Flags", "reserved bits set");
        QS_RETURN_IF_ERROR(r.u8(reserved, "Reserved"));
        if (reserved) return r.error("Reserved", "not zero");
        QS_RETURN_IF_ERROR(r.u32(nodata, "Nodata_Value"));
        if (!(flags & kVariableFlagNodata) && nodata != 0)
            return r.error("Nodata_Value", std::to_string(nodata) + " but Has_Nodata is clear (expected 0)");
        v.type = AttrType(type);
        if (flags & kVariableFlagNodata) {
            if (Status n = checkNodata(nodata, v.type); !n) return r.error("Nodata_Value", n.message());
            v.nodata = nodata;
        }
        QS_RETURN_IF_ERROR(r.f64(v.scaleFactor, "Scale_Factor"));
        if (!std::isfinite(v.scaleFactor) || v.scaleFactor == 0) return r.error("Scale_Factor", "not finite or zero");
        QS_RETURN_IF_ERROR(r.f64(v.addOffset, "Add_Offset"));
        if (!std::isfinite(v.addOffset)) return r.error("Add_Offset", "not finite");
        QS_RETURN_IF_ERROR(r.string(v.name, "Name"));
        if (v.name.empty() || v.name.size() > kMaxVariableNameBytes)
            return r.error("Name", "length " + std::to_string(v.name.size()) + " (expected 1 to " +
                                       std::to_string(kMaxVariableNameBytes) + ")");
        for (const VariableInfo& o : vars)
            if (o.name == v.name) return r.error("Name", "'" + v.name + "' names two variables");
        QS_RETURN_IF_ERROR(r.string(v.units, "Units"));
        if (v.units.size() > kMaxVariableNameBytes)
            return r.error("Units", "length " + std::to_string(v.units.size()) + " (at most " +
                                        std::to_string(kMaxVariableNameBytes) + ")");
        v.tree = k;
        vars.push_back(std::move(v));
    }
    if (r.remaining() && !allowTrailing) return r.error("end", std::to_string(r.remaining()) + " trailing bytes");
    return Status::ok();
}

}  // namespace qs::io_detail
