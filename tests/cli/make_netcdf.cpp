// Writes the NetCDF inputs of the CLI tests: a GeoTOP-like model, one whose
// dimensions are not recognisable axes, and a file of a few KB that declares a variable
// v(z, y, x) of 100000^3 values and writes none of them (huge.nc).
#include <netcdf.h>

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
    if (err.empty()) {
        // Chunked NetCDF-4 with no chunk written: the declaration alone, a few KB on disk.
        int nc = -1, dz, dy, dx, v;
        int rc = nc_create((dir + "/huge.nc").c_str(), NC_CLOBBER | NC_NETCDF4, &nc);
        if (!rc) rc = nc_def_dim(nc, "z", 100000, &dz);
        if (!rc) rc = nc_def_dim(nc, "y", 100000, &dy);
        if (!rc) rc = nc_def_dim(nc, "x", 100000, &dx);
        const int dims[3] = {dz, dy, dx};
        if (!rc) rc = nc_def_var(nc, "v", NC_UBYTE, 3, dims, &v);
        const size_t chunks[3] = {64, 64, 64};
        if (!rc) rc = nc_def_var_chunking(nc, v, NC_CHUNKED, chunks);
        if (nc >= 0) {
            const int c = nc_close(nc);
            if (!rc) rc = c;
        }
        if (rc) err = std::string("huge.nc: ") + nc_strerror(rc);
    }
    if (!err.empty()) std::fprintf(stderr, "make_netcdf: %s\n", err.c_str());
    return err.empty() ? 0 : 1;
}
