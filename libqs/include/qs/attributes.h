// QuadStack — the attribute table: what each attribute value means.
//
// Optional content of a QuadStack (file section "attributes"): for an attribute value,
// a display name (e.g. a stratigraphic unit), an RGBA colour and free key/value
// properties. Rendering uses the colours as the default transfer function.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace qs {

struct AttributeInfo {
    uint32_t value = 0;                    // the voxel value this entry describes
    std::string name;                      // UTF-8 display name
    std::array<uint8_t, 4> rgba{0, 0, 0, 255};  // sRGB colour and opacity (0..255)
    std::vector<std::pair<std::string, std::string>> properties;  // free key/value pairs

    bool operator==(const AttributeInfo&) const = default;
};

class AttributeTable {
public:
    AttributeTable() = default;
    explicit AttributeTable(std::vector<AttributeInfo> entries);

    bool empty() const { return mEntries.empty(); }
    size_t size() const { return mEntries.size(); }
    const std::vector<AttributeInfo>& entries() const { return mEntries; }
    // Entry for `value`, or nullptr. Entries are kept sorted by value.
    const AttributeInfo* find(uint32_t value) const;
    // Adds or replaces the entry of info.value.
    void set(AttributeInfo info);

    bool operator==(const AttributeTable&) const = default;

private:
    std::vector<AttributeInfo> mEntries;  // sorted by value, unique
};

// A deterministic distinct colour for a value without an entry (golden-angle hue).
std::array<uint8_t, 4> defaultAttributeColour(uint32_t value);

}  // namespace qs
