// A small synthetic NetCDF voxel model laid out like GeoTOP (TNO's national 3D model of
// the Dutch subsurface), written with the netCDF C API: coordinate variables x, y, z
// (cell centres, 100 m × 100 m × 0.5 m, y descending), class variables lithok and strat
// stored as float with a _FillValue, a crs variable with epsg_code 28992, (z, y, x)
// order. Parameters switch the variations the importer must handle.
#pragma once

#include <netcdf.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace qs::test {

struct GeotopParams {
    uint32_t nx = 12, ny = 9, nz = 20;
    bool zyx = true;           // dimension order (z, y, x); false: (x, y, z)
    bool yDescending = true;   // y coordinate runs north to south, as in GeoTOP
    bool depthAxis = false;    // z is a depth (positive = "down") instead of an elevation
    nc_type type = NC_FLOAT;   // of lithok and strat (ushort for strat when ubyte)
    bool fill = true;          // _FillValue = -127 above the surface; false: no nodata at all
    bool nanNodata = false;    // with fill: NaN above the surface and no _FillValue attribute
    bool nonUniformX = false;  // break the x spacing
    bool nonIntegral = false;  // one lithok value 2.5
    std::array<const char*, 3> dimNames{"x", "y", "z"};
};

// The georeference the model should import with: corner of the first cell and spacing.
inline constexpr double kGeotopX0 = 120000, kGeotopY0 = 480000, kGeotopZ0 = -10;  // metres, NAP
inline constexpr double kGeotopDx = 100, kGeotopDy = 100, kGeotopDz = 0.5;
inline constexpr int kGeotopFill = -127;

// Voxel (x, y, k) in QuadStack order (k up from the bottom of the model): the lithok class
// (flag values 1, 2, 3, 5, 6; repeated down the column), or -1 above the land surface.
inline int geotopLithok(uint32_t x, uint32_t y, uint32_t k, const GeotopParams& p) {
    const uint32_t surface = p.fill ? p.nz - 2 - (x + 2 * y) % 4 : p.nz;
    if (k >= surface) return -1;
    static const int kClasses[] = {1, 2, 3, 5, 6, 2, 3};
    return kClasses[((k + (x / 5)) / 3) % 7];
}
inline int geotopStrat(uint32_t x, uint32_t y, uint32_t k, const GeotopParams& p) {
    const int l = geotopLithok(x, y, k, p);
    return l < 0 ? -1 : 1000 + 100 * int(k / 7);
}

// Writes the model; returns "" or the netCDF error.
inline std::string writeGeotopLike(const std::string& path, const GeotopParams& p) {
    int nc = -1, rc = nc_create(path.c_str(), NC_CLOBBER | NC_NETCDF4, &nc);
    auto bad = [&](const char* what) {
        const std::string msg = std::string(what) + ": " + nc_strerror(rc);
        if (nc >= 0) nc_close(nc);
        return msg;
    };
    if (rc != NC_NOERR) return bad("create");
    int dx, dy, dz;
    if ((rc = nc_def_dim(nc, p.dimNames[0], p.nx, &dx)) || (rc = nc_def_dim(nc, p.dimNames[1], p.ny, &dy)) ||
        (rc = nc_def_dim(nc, p.dimNames[2], p.nz, &dz)))
        return bad("dims");
    int vx, vy, vz, crs, lithok, strat, mask;
    const int dims3[3] = {p.zyx ? dz : dx, dy, p.zyx ? dx : dz};
    const int dims2[2] = {dy, dx};
    if ((rc = nc_def_var(nc, p.dimNames[0], NC_DOUBLE, 1, &dx, &vx)) ||
        (rc = nc_def_var(nc, p.dimNames[1], NC_DOUBLE, 1, &dy, &vy)) ||
        (rc = nc_def_var(nc, p.dimNames[2], NC_DOUBLE, 1, &dz, &vz)) ||
        (rc = nc_def_var(nc, "crs", NC_INT, 0, nullptr, &crs)) ||
        (rc = nc_def_var(nc, "lithok", p.type, 3, dims3, &lithok)) ||
        (rc = nc_def_var(nc, "strat", p.type == NC_UBYTE ? NC_USHORT : p.type, 3, dims3, &strat)) ||
        (rc = nc_def_var(nc, "mask", NC_INT, 2, dims2, &mask)))
        return bad("vars");
    auto text = [&](int var, const char* name, const std::string& value) {
        return nc_put_att_text(nc, var, name, value.size(), value.c_str());
    };
    const int epsg = 28992;
    const double fill = p.nanNodata ? std::nan("") : kGeotopFill;
    const float flagValues[] = {1, 2, 3, 5, 6};
    const bool named = std::string(p.dimNames[0]) == "x";
    if ((rc = text(vx, "standard_name", named ? "projection_x_coordinate" : "band")) || (rc = text(vx, "units", "m")) ||
        (rc = text(vy, "standard_name", named ? "projection_y_coordinate" : "band")) || (rc = text(vy, "units", "m")) ||
        (rc = text(vz, "units", "m")) || (rc = text(vz, "long_name", "z coordinate relative to NAP")) ||
        (named && (rc = text(vz, "positive", p.depthAxis ? "down" : "up"))) ||
        (rc = nc_put_att_int(nc, crs, "epsg_code", NC_INT, 1, &epsg)) ||
        (rc = text(crs, "grid_mapping_name", "oblique_stereographic")) ||
        (rc = text(lithok, "long_name", "lithoklasse")) || (rc = text(lithok, "grid_mapping", "crs")) ||
        (rc = nc_put_att_float(nc, lithok, "flag_values", p.type, 5, flagValues)) ||
        (rc = text(lithok, "flag_meanings", "veen klei kleiig_zand fijn_zand matig_grof_zand")) ||
        (rc = text(strat, "long_name", "stratigrafische eenheid")) || (rc = text(strat, "grid_mapping", "crs")))
        return bad("attributes");
    if (p.fill && !p.nanNodata && ((rc = nc_put_att_double(nc, lithok, "_FillValue", p.type, 1, &fill)) ||
                   (rc = nc_put_att_double(nc, strat, "_FillValue", p.type, 1, &fill))))
        return bad("fill");
    if ((rc = nc_enddef(nc))) return bad("enddef");
    std::vector<double> xs(p.nx), ys(p.ny), zs(p.nz);
    for (uint32_t i = 0; i < p.nx; ++i) xs[i] = kGeotopX0 + (i + 0.5) * kGeotopDx + (p.nonUniformX && i > 6 ? 5 : 0);
    for (uint32_t f = 0; f < p.ny; ++f) {
        const uint32_t j = p.yDescending ? p.ny - 1 - f : f;
        ys[f] = kGeotopY0 + (j + 0.5) * kGeotopDy;
    }
    for (uint32_t f = 0; f < p.nz; ++f) {
        const uint32_t k = p.depthAxis ? p.nz - 1 - f : f;
        const double z = kGeotopZ0 + (k + 0.5) * kGeotopDz;
        zs[f] = p.depthAxis ? -z : z;
    }
    if ((rc = nc_put_var_double(nc, vx, xs.data())) || (rc = nc_put_var_double(nc, vy, ys.data())) ||
        (rc = nc_put_var_double(nc, vz, zs.data())))
        return bad("coordinates");
    std::vector<double> l, s;
    const uint32_t n0 = p.zyx ? p.nz : p.nx, n2 = p.zyx ? p.nx : p.nz;
    for (uint32_t a = 0; a < n0; ++a)
        for (uint32_t fj = 0; fj < p.ny; ++fj)
            for (uint32_t c = 0; c < n2; ++c) {
                const uint32_t fz = p.zyx ? a : c, x = p.zyx ? c : a;
                const uint32_t y = p.yDescending ? p.ny - 1 - fj : fj;
                const uint32_t k = p.depthAxis ? p.nz - 1 - fz : fz;
                const int lv = geotopLithok(x, y, k, p), sv = geotopStrat(x, y, k, p);
                l.push_back(lv < 0 ? fill : lv);
                s.push_back(sv < 0 ? fill : sv);
            }
    if (p.nonIntegral) l[l.size() / 2] = 2.5;
    std::vector<int> m(size_t(p.nx) * p.ny, 1);
    if ((rc = nc_put_var_double(nc, lithok, l.data())) || (rc = nc_put_var_double(nc, strat, s.data())) ||
        (rc = nc_put_var_int(nc, mask, m.data())))
        return bad("data");
    rc = nc_close(nc);
    nc = -1;
    return rc == NC_NOERR ? "" : bad("close");
}

}  // namespace qs::test
