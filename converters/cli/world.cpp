#include "world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <sstream>

#include "qs/crs.h"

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

nlohmann::json crsJson(const QuadStack& q) {
    if (!q.georef() || (q.georef()->epsg == 0 && q.georef()->wkt.empty())) return nullptr;
    const Georeference& g = *q.georef();
    nlohmann::json j = {{"epsg", g.epsg ? nlohmann::json(g.epsg) : nlohmann::json(nullptr)}};
    if (auto e = exportCrs(g)) {
        j["name"] = e->name;
        j["wkt"] = e->wkt;
        if (!g.epsg && e->epsg) j["epsg"] = e->epsg;
    } else {
        j["name"] = nullptr;
        j["wkt"] = g.wkt.empty() ? nlohmann::json(nullptr) : nlohmann::json(g.wkt);
        j["error"] = e.status().message();
    }
    return j;
}

nlohmann::json extentJson(const QuadStack& q) {
    if (!q.georef()) return nullptr;
    const Georeference& g = *q.georef();
    const Dims& d = q.dims();
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; ++c) {  // the eight corners (the map may rotate)
        const Vec3 p = voxelToCrs(g, {c & 1 ? double(d.w) : 0.0, c & 2 ? double(d.h) : 0.0, c & 4 ? double(d.d) : 0.0});
        for (int a = 0; a < 3; ++a) lo[size_t(a)] = std::min(lo[size_t(a)], p[size_t(a)]), hi[size_t(a)] = std::max(hi[size_t(a)], p[size_t(a)]);
    }
    return {{"x", {lo[0], hi[0]}},
            {"y", {lo[1], hi[1]}},
            {"z", {lo[2], hi[2]}},
            {"unit", g.linearUnit},
            {"vertical", g.vertical == VerticalAxis::kUp ? "up" : "down"},
            {"vertical_datum", g.verticalDatum}};
}

nlohmann::json unitsJson(const QuadStack& q) {
    nlohmann::json units = nlohmann::json::array();
    for (const AttributeInfo& a : q.attributes().entries()) units.push_back({{"value", a.value}, {"name", a.name}});
    return units;
}

std::string captureStdout(const std::function<void()>& fn) {
    std::ostringstream captured;
    struct Restore {
        std::streambuf* old;
        ~Restore() { std::cout.rdbuf(old); }
    } restore{std::cout.rdbuf(captured.rdbuf())};
    fn();
    return captured.str();
}

}  // namespace qs::cli
