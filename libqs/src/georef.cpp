#include "qs/georef.h"

#include <cmath>
#include <numbers>

namespace qs {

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

}  // namespace qs
