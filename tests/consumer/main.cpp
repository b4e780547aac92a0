// Builds a tiny layered volume, converts it and checks the round trip.
#include <cstdio>

#include <qs/qs.h>

int main() {
    auto v = qs::Volume::create({{8, 4, 6}, qs::AttrType::kU8, std::nullopt}).value();
    for (uint32_t z = 0; z < 6; ++z)
        for (uint32_t y = 0; y < 4; ++y)
            for (uint32_t x = 0; x < 8; ++x) v.set(x, y, z, z < 2 + x / 4 ? 1 : 2);
    auto q = qs::buildQuadStack(v.view());
    if (!q) return 1;
    auto back = q->decode();
    if (!back || qs::firstDifference(v.view(), back->view())) return 2;
    // QuadStack::geo: a CRS described through PROJ.
    qs::Georeference g;
    g.epsg = 28992;
    auto crs = qs::describeCrs(g);
    if (!crs) {
        std::fprintf(stderr, "describeCrs: %s\n", crs.status().message().c_str());
        return 3;
    }
    std::printf("consumer OK: QuadStack %s, %llu nodes\n", qs::kVersionString, (unsigned long long)q->nodeCount());
    return 0;
}
