#include "qs/attributes.h"

#include <algorithm>
#include <cmath>

namespace qs {

AttributeTable::AttributeTable(std::vector<AttributeInfo> entries) {
    for (auto& e : entries) set(std::move(e));
}

const AttributeInfo* AttributeTable::find(uint32_t value) const {
    auto it = std::lower_bound(mEntries.begin(), mEntries.end(), value,
                               [](const AttributeInfo& e, uint32_t v) { return e.value < v; });
    return it != mEntries.end() && it->value == value ? &*it : nullptr;
}

void AttributeTable::set(AttributeInfo info) {
    auto it = std::lower_bound(mEntries.begin(), mEntries.end(), info.value,
                               [](const AttributeInfo& e, uint32_t v) { return e.value < v; });
    if (it != mEntries.end() && it->value == info.value)
        *it = std::move(info);
    else
        mEntries.insert(it, std::move(info));
}

std::array<uint8_t, 4> defaultAttributeColour(uint32_t value) {
    // Golden-angle hue walk with alternating lightness: neighbouring values get
    // clearly different colours. Integer arithmetic only, so it is bit-stable.
    const uint32_t hue = uint32_t((uint64_t(value) * 137508u) % 360000u);  // millidegrees
    const uint32_t sector = hue / 60000u, f = hue % 60000u;                 // f in [0, 60000)
    const uint32_t v = (value & 1) ? 235 : 200, s = (value & 2) ? 150 : 200;  // of 255
    const uint32_t p = v * (255 - s) / 255;
    const uint32_t q = v * (255 - s * f / 60000u) / 255;
    const uint32_t t = v * (255 - s * (60000u - f) / 60000u) / 255;
    uint32_t r = v, g = t, b = p;
    switch (sector) {
        case 0: r = v, g = t, b = p; break;
        case 1: r = q, g = v, b = p; break;
        case 2: r = p, g = v, b = t; break;
        case 3: r = p, g = q, b = v; break;
        case 4: r = t, g = p, b = v; break;
        default: r = v, g = p, b = q; break;
    }
    return {uint8_t(r), uint8_t(g), uint8_t(b), 255};
}

}  // namespace qs
