// QuadStack converters — rendered images out (PNG through libpng, OpenEXR) and transfer
// functions in (JSON files and the CLI's --hide / --opacity lists). qs/render.h defines the
// images and the transfer function.
//
// PNG: 8-bit RGBA with straight (not premultiplied) alpha: for a pixel of premultiplied
// RGBA (r, g, b, a), the bytes are round(255 · clamp(c / a)) for c = r, g, b (0 where
// a = 0) and round(255 · clamp(a)). Colours are written as computed (no gamma change).
//
// OpenEXR: channels R, G, B, A as HALF (premultiplied, as OpenEXR expects) and Z as FLOAT
// (the depth: distance from the eye in voxel units, +infinity where the ray shows
// nothing), ZIP compression, scanlines top to bottom.
//
// Transfer function JSON (every field optional; unknown fields are errors):
//
//   { "background": [r, g, b, a],                  // 0..1, straight RGBA
//     "attributes": [
//       { "value": 3,                              // attribute value (or "name": a unit name)
//         "color": [r, g, b] | "#rrggbb",          // 0..1 floats or hex
//         "opacity": 0.2,                          // per voxel of path length, 0..1
//         "visible": false },
//       ... ] }
//
// An attribute entry changes only the fields it names: the others keep what the transfer
// function gave that value before (the file's attribute table, or the default rule).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "qs/attributes.h"
#include "qs/render.h"
#include "qs/status.h"

namespace qs::convert {

// The PNG file bytes of an image. kInvalidArgument for an empty image.
Expected<std::vector<uint8_t>> encodePng(const Image& image);
// The 8-bit value PNG stores for channel c (0..3) of pixel (x, y).
uint8_t pngByte(const Image& image, uint32_t x, uint32_t y, int c);
Status writePng(const std::string& path, const Image& image);  // atomic
Status writeExr(const std::string& path, const Image& image);  // atomic
// By extension: .png or .exr (case-insensitive); kInvalidArgument for another one.
Status writeImage(const std::string& path, const Image& image);

// Units are named by their attribute value or, given `units` (the file's attribute
// table), by their name (exact, else case-insensitive).
//
// Applies a transfer function JSON document to `tf` (and `background`, when it names
// one). kInvalidArgument with a message naming `what` and the field on any error.
Status applyTransferFunctionJson(const std::string& json, const std::string& what, TransferFunction& tf,
                                 std::array<float, 4>& background, const AttributeTable* units = nullptr);
// The same from a file.
Status applyTransferFunctionFile(const std::string& path, TransferFunction& tf, std::array<float, 4>& background,
                                 const AttributeTable* units = nullptr);

// "3,5,9" or "Clay,Peat": hides these units. kInvalidArgument naming the known units for
// anything else.
Status applyHideList(const std::string& list, TransferFunction& tf, const AttributeTable* units = nullptr);
// "7=0.2,Clay=1": sets these units' opacities (0..1).
Status applyOpacityList(const std::string& list, TransferFunction& tf, const AttributeTable* units = nullptr);

}  // namespace qs::convert
