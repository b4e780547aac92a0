#include "world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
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

Proportions proportionsOf(const std::string& option, const std::optional<Georeference>& g, const Dims& d) {
    std::optional<double> e;
    if (option != "auto") {
        char* end = nullptr;
        e = std::strtod(option.c_str(), &end);
        if (option.empty() || end != option.c_str() + option.size() || !(*e > 0) || !std::isfinite(*e))
            fail("--exaggeration must be auto or a positive number (got '" + option + "')");
    }
    return unwrap(qs::proportionsOf(g, d, e));
}

namespace {

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

}  // namespace

std::string extentText(const QuadStack& q) {
    const nlohmann::json e = extentJson(q);
    if (e.is_null()) return "no georeference";
    std::string s;
    for (const char* a : {"x", "y", "z"})
        s += std::string(s.empty() ? "" : ", ") + a + " [" + number(e[a][0].get<double>()) + ", " +
             number(e[a][1].get<double>()) + "]";
    return s + " (" + e["unit"].get<std::string>() + ")";
}

std::array<uint32_t, 2> worldColumn(const QuadStack& q, double x, double y) {
    requireGeoref(q);
    std::array<uint32_t, 2> column{};
    auto runs = boreholeAt(q, x, y, &column);
    if (!runs) fail(runs.status().message() + "; the model's extent is " + extentText(q));
    return column;
}

Box worldBoxToVoxels(const QuadStack& q, const std::array<double, 6>& c, const std::string& option) {
    const Georeference& g = requireGeoref(q);
    const Dims& d = q.dims();
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 8; ++k) {
        const Vec3 p{c[k & 1 ? 3 : 0], c[k & 2 ? 4 : 1], c[k & 4 ? 5 : 2]};
        const Vec3 v = unwrap(crsToVoxel(g, p));
        for (size_t a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    }
    auto snap = [](double v) { return std::abs(v - std::round(v)) <= 1e-6 ? std::round(v) : v; };
    const double size[3] = {double(d.w), double(d.h), double(d.d)};
    std::array<uint32_t, 3> b0{}, b1{};
    for (size_t a = 0; a < 3; ++a) {
        const double l = std::floor(snap(lo[a])), h = std::ceil(snap(hi[a]));
        if (!(l >= 0 && h <= size[a] && l < h))
            fail(option + " (" + number(c[0]) + ", " + number(c[1]) + ", " + number(c[2]) + ") .. (" + number(c[3]) +
                 ", " + number(c[4]) + ", " + number(c[5]) + ") is " + (l < h ? "not inside" : "empty within") +
                 " the model: it maps to voxels [" + number(lo[0]) + ", " + number(hi[0]) + "] x [" + number(lo[1]) +
                 ", " + number(hi[1]) + "] x [" + number(lo[2]) + ", " + number(hi[2]) + "] of " +
                 std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d) +
                 "; the model's extent is " + extentText(q));
        b0[a] = uint32_t(l);
        b1[a] = uint32_t(h);
    }
    return Box{b0[0], b0[1], b0[2], b1[0], b1[1], b1[2]};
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
