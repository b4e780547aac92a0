// Writes the NetCDF inputs of the CLI tests: a GeoTOP-like model and one whose
// dimensions are not recognisable axes.
#include <cstdio>
#include <string>

#include "gis/geotop_like.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_netcdf OUT_DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    qs::test::GeotopParams p;
    std::string err = qs::test::writeGeotopLike(dir + "/geotop.nc", p);
    p.dimNames = {"a", "b", "c"};
    if (err.empty()) err = qs::test::writeGeotopLike(dir + "/badaxes.nc", p);
    if (!err.empty()) std::fprintf(stderr, "make_netcdf: %s\n", err.c_str());
    return err.empty() ? 0 : 1;
}
