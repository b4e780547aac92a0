// The affine voxel <-> CRS map of a georeference: arithmetic only (interpreting the CRS
// itself, with PROJ and GeographicLib, is geo.cpp in the target QuadStack::geo).
#include "qs/georef.h"

#include <array>
#include <cmath>
#include <numbers>

#include "geo_format.h"
#include "qs/geo.h"

namespace qs {

using detail::fmt;

namespace {

// A 3x3 inverse of the linear part of the voxel -> CRS map.
bool invert3(const std::array<double, 16>& m, std::array<double, 9>& inv) {
    const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    const double scale = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d) + std::abs(e) + std::abs(f) +
                         std::abs(g) + std::abs(h) + std::abs(i);
    if (!(std::abs(det) > 1e-12 * scale * scale * scale)) return false;
    inv = {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
           (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
           (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
    return true;
}


}  // namespace

std::array<double, 3> voxelSpacing(const Georeference& g) {
    const auto& m = g.voxelToCrs;
    std::array<double, 3> s{};
    for (size_t c = 0; c < 3; ++c) s[c] = std::sqrt(m[c] * m[c] + m[4 + c] * m[4 + c] + m[8 + c] * m[8 + c]);
    return s;
}

Georeference Georeference::fromOriginSpacing(std::array<double, 3> origin, std::array<double, 3> spacing,
                                             double rotationDegrees, VerticalAxis vertical) {
    Georeference g;
    const double a = rotationDegrees * std::numbers::pi / 180.0;
    const double c = std::cos(a), s = std::sin(a);
    const double zs = vertical == VerticalAxis::kDown ? -spacing[2] : spacing[2];
    g.voxelToCrs = {c * spacing[0], -s * spacing[1], 0, origin[0],  //
                    s * spacing[0], c * spacing[1],  0, origin[1],  //
                    0,              0,               zs, origin[2],  //
                    0,              0,               0, 1};
    g.vertical = vertical;
    return g;
}

Vec3 voxelToCrs(const Georeference& g, const Vec3& v) {
    const auto& m = g.voxelToCrs;
    return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2] + m[3], m[4] * v[0] + m[5] * v[1] + m[6] * v[2] + m[7],
            m[8] * v[0] + m[9] * v[1] + m[10] * v[2] + m[11]};
}

Expected<Vec3> crsToVoxel(const Georeference& g, const Vec3& p) {
    const auto& m = g.voxelToCrs;
    if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
        return Status(ErrorCode::kInvalidArgument, "voxel-to-CRS matrix is not affine (last row must be 0 0 0 1)");
    std::array<double, 9> inv;
    if (!invert3(m, inv)) return Status(ErrorCode::kInvalidArgument, "voxel-to-CRS matrix is singular");
    const double x = p[0] - m[3], y = p[1] - m[7], z = p[2] - m[11];
    return Vec3{inv[0] * x + inv[1] * y + inv[2] * z, inv[3] * x + inv[4] * y + inv[5] * z,
                inv[6] * x + inv[7] * y + inv[8] * z};
}

Expected<std::array<uint32_t, 3>> crsToVoxelIndex(const Georeference& g, const Dims& dims, const Vec3& p) {
    QS_ASSIGN_OR_RETURN(Vec3 v, crsToVoxel(g, p));
    const double fx = std::floor(v[0]), fy = std::floor(v[1]), fz = std::floor(v[2]);
    if (!(fx >= 0 && fy >= 0 && fz >= 0 && fx < dims.w && fy < dims.h && fz < dims.d))
        return Status(ErrorCode::kOutOfRange, "point (" + fmt(p[0]) + ", " + fmt(p[1]) + ", " + fmt(p[2]) +
                                                  ") is outside the model: it maps to voxel (" + fmt(v[0]) + ", " +
                                                  fmt(v[1]) + ", " + fmt(v[2]) + "), the model is " +
                                                  std::to_string(dims.w) + "x" + std::to_string(dims.h) + "x" +
                                                  std::to_string(dims.d));
    return std::array<uint32_t, 3>{uint32_t(fx), uint32_t(fy), uint32_t(fz)};
}

}  // namespace qs
