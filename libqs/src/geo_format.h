// Internal to libqs: how georeferencing messages print a coordinate (georef.cpp, geo.cpp).
#pragma once

#include <cstdio>
#include <string>

namespace qs::detail {

inline std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

}  // namespace qs::detail
