// Writes the NetCDF inputs of the CLI tests: a GeoTOP-like model, one whose
// dimensions are not recognisable axes, a file of a few KB that declares a variable
// v(z, y, x) of 100000^3 values and writes none of them (huge.nc), and a model of several
// variables on one grid (geotop_vars.nc: strat int16 with _FillValue and flag_values /
// flag_meanings, lithok int8 varying inside the units, two float probabilities
// kans_zand and kans_klei in [0, 1], and `dikte` on another grid).
#include <netcdf.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gis/geotop_like.h"

namespace {

std::string writeVariables(const std::string& path) {
    const qs::test::GeotopParams p;  // 12 x 9 x 20, EPSG:28992, 100 m x 100 m x 0.5 m
    int nc = -1, rc = nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &nc);
    auto bad = [&](const char* what) {
        const std::string msg = std::string(what) + ": " + nc_strerror(rc);
        if (nc >= 0) nc_close(nc);
        return msg;
    };
    if (rc) return bad("create");
    int dx, dy, dz, dz2, vx, vy, vz, crs, strat, lithok, zand, klei, dikte;
    if ((rc = nc_def_dim(nc, "x", p.nx, &dx)) || (rc = nc_def_dim(nc, "y", p.ny, &dy)) ||
        (rc = nc_def_dim(nc, "z", p.nz, &dz)) || (rc = nc_def_dim(nc, "z_coarse", p.nz / 2, &dz2)))
        return bad("dims");
    const int zyx[3] = {dz, dy, dx}, coarse[3] = {dz2, dy, dx};
    if ((rc = nc_def_var(nc, "x", NC_DOUBLE, 1, &dx, &vx)) || (rc = nc_def_var(nc, "y", NC_DOUBLE, 1, &dy, &vy)) ||
        (rc = nc_def_var(nc, "z", NC_DOUBLE, 1, &dz, &vz)) || (rc = nc_def_var(nc, "crs", NC_INT, 0, nullptr, &crs)) ||
        (rc = nc_def_var(nc, "strat", NC_SHORT, 3, zyx, &strat)) ||
        (rc = nc_def_var(nc, "lithok", NC_BYTE, 3, zyx, &lithok)) ||
        (rc = nc_def_var(nc, "kans_zand", NC_FLOAT, 3, zyx, &zand)) ||
        (rc = nc_def_var(nc, "kans_klei", NC_FLOAT, 3, zyx, &klei)) ||
        (rc = nc_def_var(nc, "dikte", NC_FLOAT, 3, coarse, &dikte)))
        return bad("vars");
    auto text = [&](int var, const char* name, const std::string& value) {
        return nc_put_att_text(nc, var, name, value.size(), value.c_str());
    };
    const int epsg = 28992;
    const short stratFill = -32768, stratFlags[] = {1000, 1100, 1200};
    const signed char lithokFill = -127, lithokFlags[] = {1, 2, 3, 5, 6};
    const float nan = std::nanf("");
    if ((rc = text(vx, "standard_name", "projection_x_coordinate")) || (rc = text(vx, "units", "m")) ||
        (rc = text(vy, "standard_name", "projection_y_coordinate")) || (rc = text(vy, "units", "m")) ||
        (rc = text(vz, "units", "m")) || (rc = text(vz, "positive", "up")) ||
        (rc = nc_put_att_int(nc, crs, "epsg_code", NC_INT, 1, &epsg)) ||
        (rc = nc_put_att_short(nc, strat, "_FillValue", NC_SHORT, 1, &stratFill)) ||
        (rc = nc_put_att_short(nc, strat, "flag_values", NC_SHORT, 3, stratFlags)) ||
        (rc = text(strat, "flag_meanings", "NAWA BXWI KRWY")) || (rc = text(strat, "grid_mapping", "crs")) ||
        (rc = nc_put_att_schar(nc, lithok, "_FillValue", NC_BYTE, 1, &lithokFill)) ||
        (rc = nc_put_att_schar(nc, lithok, "flag_values", NC_BYTE, 5, lithokFlags)) ||
        (rc = text(lithok, "flag_meanings", "veen klei kleiig_zand fijn_zand matig_grof_zand")) ||
        (rc = text(lithok, "grid_mapping", "crs")) || (rc = text(lithok, "units", "1")) ||
        (rc = nc_put_att_float(nc, zand, "_FillValue", NC_FLOAT, 1, &nan)) || (rc = text(zand, "units", "1")) ||
        (rc = nc_put_att_float(nc, klei, "_FillValue", NC_FLOAT, 1, &nan)) || (rc = text(klei, "units", "1")))
        return bad("attributes");
    if ((rc = nc_enddef(nc))) return bad("enddef");
    std::vector<double> xs(p.nx), ys(p.ny), zs(p.nz);
    for (uint32_t i = 0; i < p.nx; ++i) xs[i] = qs::test::kGeotopX0 + (i + 0.5) * qs::test::kGeotopDx;
    for (uint32_t j = 0; j < p.ny; ++j) ys[j] = qs::test::kGeotopY0 + (j + 0.5) * qs::test::kGeotopDy;
    for (uint32_t k = 0; k < p.nz; ++k) zs[k] = qs::test::kGeotopZ0 + (k + 0.5) * qs::test::kGeotopDz;
    if ((rc = nc_put_var_double(nc, vx, xs.data())) || (rc = nc_put_var_double(nc, vy, ys.data())) ||
        (rc = nc_put_var_double(nc, vz, zs.data())))
        return bad("coordinates");
    std::vector<short> s;
    std::vector<signed char> l;
    std::vector<float> pz, pk, d(size_t(p.nx) * p.ny * (p.nz / 2), 1.5f);
    for (uint32_t k = 0; k < p.nz; ++k)
        for (uint32_t y = 0; y < p.ny; ++y)
            for (uint32_t x = 0; x < p.nx; ++x) {
                const int lv = qs::test::geotopLithok(x, y, k, p), sv = qs::test::geotopStrat(x, y, k, p);
                s.push_back(sv < 0 ? stratFill : short(sv));
                l.push_back(lv < 0 ? lithokFill : static_cast<signed char>(lv));
                // Probabilities in [0, 1] that vary smoothly inside the units.
                const float q = lv < 0 ? nan : float((x * 7 + y * 3 + k * 5) % 101) / 100.0f;
                pz.push_back(q);
                pk.push_back(lv < 0 ? nan : 1.0f - q);
            }
    if ((rc = nc_put_var_short(nc, strat, s.data())) || (rc = nc_put_var_schar(nc, lithok, l.data())) ||
        (rc = nc_put_var_float(nc, zand, pz.data())) || (rc = nc_put_var_float(nc, klei, pk.data())) ||
        (rc = nc_put_var_float(nc, dikte, d.data())))
        return bad("data");
    rc = nc_close(nc);
    nc = -1;
    return rc == NC_NOERR ? "" : bad("close");
}

}  // namespace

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
    if (err.empty()) err = writeVariables(dir + "/geotop_vars.nc");
    if (!err.empty()) std::fprintf(stderr, "make_netcdf: %s\n", err.c_str());
    return err.empty() ? 0 : 1;
}
