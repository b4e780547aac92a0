// Transfer functions from JSON and from the CLI's lists (format in qs/convert/render_io.h).
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "qs/convert/render_io.h"
#include "qs/io.h"

namespace qs::convert {

namespace {

using nlohmann::json;

Status bad(const std::string& what, const std::string& m) { return {ErrorCode::kInvalidArgument, what + ": " + m}; }

bool unit(const json& v) { return v.is_number() && v.get<double>() >= 0.0 && v.get<double>() <= 1.0; }

Status readColour(const json& v, const std::string& what, std::array<float, 3>& rgb) {
    if (v.is_string()) {
        const std::string s = v.get<std::string>();
        if (s.size() == 7 && s[0] == '#') {
            uint32_t x = 0;
            const auto r = std::from_chars(s.data() + 1, s.data() + 7, x, 16);
            if (r.ec == std::errc() && r.ptr == s.data() + 7) {
                for (int c = 0; c < 3; ++c) rgb[c] = float((x >> (16 - 8 * c)) & 0xFFu) / 255.0f;
                return Status::ok();
            }
        }
        return bad(what, "must be \"#rrggbb\" or [r, g, b] in 0..1, got \"" + s + "\"");
    }
    if (!v.is_array() || v.size() != 3 || !unit(v[0]) || !unit(v[1]) || !unit(v[2]))
        return bad(what, "must be [r, g, b] with components in 0..1, or \"#rrggbb\"");
    for (int c = 0; c < 3; ++c) rgb[c] = v[c].get<float>();
    return Status::ok();
}

// The value of a unit name in the attribute table (exact, else case-insensitive).
bool valueOfName(const std::string& name, const AttributeTable* units, uint32_t& v) {
    if (!units) return false;
    auto lower = [](std::string s) {
        for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
        return s;
    };
    for (int pass = 0; pass < 2; ++pass)
        for (const AttributeInfo& a : units->entries())
            if (!a.name.empty() && (pass ? lower(a.name) == lower(name) : a.name == name)) {
                v = a.value;
                return true;
            }
    return false;
}

std::string knownNames(const AttributeTable* units) {
    std::string s;
    if (units)
        for (const AttributeInfo& a : units->entries())
            if (!a.name.empty()) s += (s.empty() ? "" : ", ") + a.name + " (" + std::to_string(a.value) + ")";
    return s.empty() ? std::string("the file names no units") : "units: " + s;
}

Status applyEntry(const json& e, const std::string& what, TransferFunction& tf, const AttributeTable* units) {
    if (!e.is_object()) return bad(what, "must be an object");
    for (const auto& [key, unused] : e.items())
        if (key != "value" && key != "name" && key != "color" && key != "opacity" && key != "visible")
            return bad(what, "unknown field '" + key + "' (expected value or name, color, opacity, visible)");
    uint32_t value = 0;
    if (e.contains("name") && !e.contains("value")) {
        if (!e["name"].is_string()) return bad(what + ".name", "must be a unit name (a string)");
        if (!valueOfName(e["name"].get<std::string>(), units, value))
            return bad(what + ".name", "no unit named '" + e["name"].get<std::string>() + "' (" + knownNames(units) + ")");
    } else {
        if (!e.contains("value") || !e["value"].is_number_unsigned() || e["value"].get<uint64_t>() > UINT32_MAX)
            return bad(what + ".value", "must be an attribute value (an integer 0..4294967295), or give a unit's name");
        value = e["value"].get<uint32_t>();
    }
    TfEntry entry = tf.lookup(value);
    if (e.contains("color")) QS_RETURN_IF_ERROR(readColour(e["color"], what + ".color", entry.rgb));
    if (e.contains("opacity")) {
        if (!unit(e["opacity"])) return bad(what + ".opacity", "must be a number in [0, 1]");
        entry.opacity = e["opacity"].get<float>();
    }
    if (e.contains("visible")) {
        if (!e["visible"].is_boolean()) return bad(what + ".visible", "must be true or false");
        entry.visible = e["visible"].get<bool>();
    }
    tf.set(value, entry);
    return Status::ok();
}

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> items;
    if (list.empty()) return {std::string()};  // one empty item: an error for the callers
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) items.push_back(item);
    if (!list.empty() && list.back() == ',') items.emplace_back();
    return items;
}

bool parseValue(const std::string& s, uint32_t& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

Status applyTransferFunctionJson(const std::string& text, const std::string& what, TransferFunction& tf,
                                 std::array<float, 4>& background, const AttributeTable* units) {
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, or out_of_range for a number beyond a double (1e400)
        return bad(what, std::string("not valid JSON (") + e.what() + ")");
    }
    if (!doc.is_object()) return bad(what, "must be a JSON object with \"attributes\" and/or \"background\"");
    for (const auto& [key, unused] : doc.items())
        if (key != "attributes" && key != "background")
            return bad(what, "unknown field '" + key + "' (expected attributes, background)");
    TransferFunction out = tf;
    std::array<float, 4> bg = background;
    if (doc.contains("background")) {
        const json& b = doc["background"];
        if (!b.is_array() || b.size() != 4 || !unit(b[0]) || !unit(b[1]) || !unit(b[2]) || !unit(b[3]))
            return bad(what + ": background", "must be [r, g, b, a] with components in 0..1");
        for (int c = 0; c < 4; ++c) bg[c] = b[c].get<float>();
    }
    if (doc.contains("attributes")) {
        const json& a = doc["attributes"];
        if (!a.is_array()) return bad(what + ": attributes", "must be an array of objects");
        for (size_t i = 0; i < a.size(); ++i)
            QS_RETURN_IF_ERROR(applyEntry(a[i], what + ": attributes[" + std::to_string(i) + "]", out, units));
    }
    tf = std::move(out);
    background = bg;
    return Status::ok();
}

Status applyTransferFunctionFile(const std::string& path, TransferFunction& tf, std::array<float, 4>& background,
                                 const AttributeTable* units) {
    QS_RETURN_IF_ERROR(checkRegularFile(path, "transfer function"));
    std::ifstream f(path);
    if (!f) return {ErrorCode::kIoError, "cannot open transfer function '" + path + "': " + std::strerror(errno)};
    std::stringstream ss;
    ss << f.rdbuf();
    return applyTransferFunctionJson(ss.str(), path, tf, background, units);
}

Status applyHideList(const std::string& list, TransferFunction& tf, const AttributeTable* units) {
    TransferFunction out = tf;
    for (const std::string& item : splitList(list)) {
        uint32_t v = 0;
        if (!parseValue(item, v) && !valueOfName(item, units, v))
            return {ErrorCode::kInvalidArgument, "--hide: '" + item +
                                                     "' is not an attribute value or unit name (expected a list like "
                                                     "3,5,9 or Clay,Peat; " + knownNames(units) + ")"};
        out.hide(v);
    }
    tf = std::move(out);
    return Status::ok();
}

Status applyOpacityList(const std::string& list, TransferFunction& tf, const AttributeTable* units) {
    TransferFunction out = tf;
    for (const std::string& item : splitList(list)) {
        const size_t eq = item.find('=');
        uint32_t v = 0;
        float op = -1.0f;
        bool ok = eq != std::string::npos &&
                  (parseValue(item.substr(0, eq), v) || valueOfName(item.substr(0, eq), units, v));
        if (ok) {
            const std::string o = item.substr(eq + 1);
            const auto r = std::from_chars(o.data(), o.data() + o.size(), op);
            ok = !o.empty() && r.ec == std::errc() && r.ptr == o.data() + o.size() && op >= 0.0f && op <= 1.0f;
        }
        if (!ok)
            return {ErrorCode::kInvalidArgument,
                    "--opacity: '" + item +
                        "' is not VALUE=OPACITY (a value or unit name) with an opacity in [0, 1] (e.g. 7=0.2,Clay=1)"};
        QS_RETURN_IF_ERROR(out.setOpacity(v, op));
    }
    tf = std::move(out);
    return Status::ok();
}

}  // namespace qs::convert
