// Section codecs of the .qs format (format-spec/quadstack-format.md): the bytes of each
// section of a QuadStack on its way out, and the decoders of the optional ATTR and GEOR
// sections on the way in. The container around them is container.cpp.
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

Expected<std::vector<PendingSection>> encodeSections(const QuadStack& q, const WriteOptions& options) {
    const auto& sec = q.sections();
    std::vector<PendingSection> sections;
    sections.push_back({kSectionTree, kSectionFlagRequired, bytesOf(sec.nodes)});
    sections.push_back({kSectionGstacks, kSectionFlagRequired, bytesOf(sec.intervals)});
    sections.push_back({kSectionHfDirectory, kSectionFlagRequired, bytesOf(sec.heightfields)});
    sections.push_back({kSectionHfData, kSectionFlagRequired, bytesOf(sec.heightfieldData)});
    sections.push_back({kSectionPalette, kSectionFlagRequired, bytesOf(sec.palette)});
    // Format 1.1 only where a 1.1 feature is used: FEAT right after PALT (spec §15.1).
    if (const uint64_t features = requiredFeatures(q)) {
        std::vector<uint8_t> feat(kFeatureSectionSize, 0);
        for (int i = 0; i < 8; ++i) feat[size_t(i)] = uint8_t(features >> (8 * i));
        sections.push_back({kSectionFeatures, kSectionFlagRequired, std::move(feat)});
    }
    // Brick_Intervals (spec §15.2): the brick directory and data right after FEAT.
    if (!sec.bricks.empty()) {
        sections.push_back({kSectionBrickDirectory, kSectionFlagRequired, bytesOf(sec.bricks)});
        sections.push_back({kSectionBrickData, kSectionFlagRequired, bytesOf(sec.brickData)});
    }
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
    return sections;
}

}  // namespace qs::io_detail
