#include "world.h"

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

}  // namespace qs::cli
