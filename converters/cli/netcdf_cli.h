// qs — NetCDF inputs and outputs of `qs convert` (and of every command that opens a
// volume): the glue between converters/netcdf and the CLI's VolumeInput.
#pragma once

#include <string>

#include "cli.h"

namespace qs::cli {

// Opens a CF NetCDF voxel model (`variable` empty: its only 3D variable). Import notes go
// to stderr.
// maxVoxelsPerByte: convert::NetcdfImportOptions (0: its default).
VolumeInput openNetcdf(const std::string& path, const std::string& variable, uint64_t maxVoxelsPerByte = 0);

// Writes an input as NetCDF-4, in the layout recorded when it was imported from NetCDF
// (the .qs metadata's source.layout), else CF defaults.
void writeNetcdfOutput(const VolumeInput& in, const std::string& out, bool progress = false);

}  // namespace qs::cli
