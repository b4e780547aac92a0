#include "world.h"

#include <algorithm>
#include <cctype>

namespace qs::cli {

const Georeference& requireGeoref(const QuadStack& q) {
    if (!q.georef())
        fail("the file has no georeference (set one with 'qs georef FILE --epsg N --origin X Y Z --spacing DX DY DZ')");
    return *q.georef();
}

GeoTransform requireGeoTransform(const QuadStack& q) {
    return unwrap(GeoTransform::create(requireGeoref(q)));
}

std::string unitName(const QuadStack& q, uint32_t value) {
    const AttributeInfo* a = q.attributes().find(value);
    return a ? a->name : "";
}

uint32_t resolveUnit(const QuadStack& q, const std::string& text) {
    if (!text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); })) {
        try {
            const unsigned long long v = std::stoull(text);
            if (v <= 0xFFFFFFFFull) return uint32_t(v);
        } catch (const std::exception&) {
        }
        fail("attribute value '" + text + "' does not fit 32 bits");
    }
    auto lower = [](std::string s) {
        std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        return s;
    };
    const auto& entries = q.attributes().entries();
    for (const AttributeInfo& a : entries)
        if (a.name == text) return a.value;
    for (const AttributeInfo& a : entries)
        if (lower(a.name) == lower(text)) return a.value;
    std::string names;
    for (const AttributeInfo& a : entries)
        if (!a.name.empty()) names += (names.empty() ? "" : ", ") + a.name + " (" + std::to_string(a.value) + ")";
    fail("no unit named '" + text + "' in the attribute table" + (names.empty() ? " (the file has no unit names)" : ": " + names));
}

}  // namespace qs::cli
