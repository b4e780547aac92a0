// qs — NetCDF inputs and outputs of `qs convert` (and of every command that opens a
// volume): the glue between converters/netcdf and the CLI's VolumeInput.
#pragma once

#include <string>

#include "cli.h"

namespace qs::cli {

// Opens a CF NetCDF voxel model: the variables named (in that order), or without names
// every 3D variable of the file. They must lie on one grid (the same dimensions as the
// first): a variable on another grid is an error naming it (exit 2). Import notes go to
// stderr. maxVoxelsPerByte: convert::NetcdfImportOptions (0: its default).
// `tolerances`: the scalar variables to store quantised, with their tolerance (every one
// must be among those imported).
VolumeInput openNetcdf(const std::string& path, const std::vector<std::string>& variables,
                       uint64_t maxVoxelsPerByte = 0, const std::map<std::string, double>& tolerances = {});

// Writes an input (and its `more` variables) as NetCDF-4, each variable in the layout
// recorded when it was imported from NetCDF (the .qs metadata's source.layout, or
// source.layouts by variable name), else CF defaults.
void writeNetcdfOutput(const VolumeInput& in, const std::string& out, bool progress = false);

}  // namespace qs::cli
