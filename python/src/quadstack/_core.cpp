// QuadStack — Python bindings: the compiled half of the `quadstack` package
// (module quadstack._core, nanobind over libqs).
//
// This module owns the QuadStack objects and runs every loop over voxels or points with
// the GIL released; libqs errors (qs::Status) become the package's exception classes
// (quadstack/_errors.py) with the library's message and numbered code. Axis orders,
// slicing, dtype checks and the optional pandas / xarray conversions are done by the
// Python half (quadstack/_api.py), which allocates output arrays with numpy so that the
// functions here only fill them: no array is copied on its way in or out.
//
// Frames (as in qs/geo.h): voxel points are (x, y, z) voxel indices, z up; world points
// are (X, Y, Z) in the georeference's CRS; lon/lat points are (longitude, latitude,
// height) in WGS84 degrees and the CRS's vertical. A continuous point lies in the voxel
// whose unit cube contains it (floor of its voxel coordinates).
#include "bindings.h"

using namespace qspy;

namespace {

void translateStatusError(const std::exception_ptr& p, void*) {
    try {
        std::rethrow_exception(p);
    } catch (const StatusError& e) {
        try {
            nb::object exc = nb::module_::import_("quadstack._errors")
                                 .attr("from_code")(int(e.status.code()), e.status.message());
            PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(exc.ptr())), exc.ptr());
        } catch (nb::python_error& pe) {
            pe.restore();
        }
    }
}
}  // namespace

// --- tiled build (quadstack.dask) -----------------------------------------------------

namespace {

// The tiles of a w x h plane: (x0, y0, w, h) in the order of the file.
std::vector<std::array<uint32_t, 4>> tileGridOf(uint32_t w, uint32_t h, uint32_t d, uint32_t tile) {
    const qs::TileGrid g = unwrap(qs::tileGrid({w, h, d}, tile));
    std::vector<std::array<uint32_t, 4>> out;
    for (const auto& r : g.tiles) out.push_back({r.x0, r.y0, r.w, r.h});
    return out;
}

// Assembles tiles (bytes of .qs files, one per tile of tileGridOf) into one QuadStack.
Core assembleTiles(uint32_t w, uint32_t h, uint32_t d, const std::string& dtype, std::optional<uint32_t> nodata,
                   uint32_t tile, const std::vector<nb::bytes>& tiles, bool mipmaps, unsigned threads) {
    qs::VolumeDesc desc;
    desc.dims = {w, h, d};
    desc.type = dtype == "uint8" ? qs::AttrType::kU8 : dtype == "uint16" ? qs::AttrType::kU16 : qs::AttrType::kU32;
    desc.nodata = nodata;
    qs::TileGrid g = unwrap(qs::tileGrid(desc.dims, tile));
    if (tiles.size() != g.tiles.size())
        fail(qs::ErrorCode::kInvalidArgument,
             "got " + std::to_string(tiles.size()) + " tiles for a grid of " + std::to_string(g.tiles.size()));
    qs::TileAssembler as(desc, std::move(g));
    for (size_t i = 0; i < tiles.size(); ++i) {
        const auto* p = static_cast<const uint8_t*>(tiles[i].data());
        check(as.add(i, std::vector<uint8_t>(p, p + tiles[i].size())));
    }
    Core c;
    {
        nb::gil_scoped_release release;
        c.q = unwrap(as.finish());
        if (mipmaps) {
            qs::MipmapOptions mo;
            mo.threads = threads;
            c.q.setMipmaps(unwrap(qs::buildMipmaps(c.q, mo)));
        }
    }
    return c;
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "Compiled core of the quadstack package (nanobind over libqs). Use the `quadstack` package instead.";
    nb::register_exception_translator(translateStatusError);
    m.attr("VERSION") = qs::kVersionString;
    m.attr("FORMAT_VERSION") = std::to_string(qs::kFormatMajor) + "." + std::to_string(qs::kFormatMinor);
    m.def("error_code_name", [](int code) { return std::string(qs::errorCodeName(qs::ErrorCode(code))); }, "code"_a,
          "Short stable name of a libqs error code, e.g. 'checksum-mismatch' for 6.");
    m.attr("DECODE_LIMIT_BYTES") = qs::kDefaultDecodeLimitBytes;
    m.def("tile_grid", &tileGridOf, "w"_a, "h"_a, "d"_a, "tile"_a,
          "The tiles of a tiled build: (x0, y0, w, h) per tile, in the order of the file.");
    m.def("assemble_tiles", &assembleTiles, "w"_a, "h"_a, "d"_a, "dtype"_a, "nodata"_a, "tile"_a, "tiles"_a,
          "mipmaps"_a = true, "threads"_a = 0,
          "Assembles the tiles' .qs bytes (one per tile of tile_grid) into one QuadStack.");

    bindMetadata(m);
    nb::class_<Core> core = bindQuadStack(m);
    bindQueries(core);
    bindRender(core);
    bindSurface(core);
}
