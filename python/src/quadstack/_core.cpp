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

NB_MODULE(_core, m) {
    m.doc() = "Compiled core of the quadstack package (nanobind over libqs). Use the `quadstack` package instead.";
    nb::register_exception_translator(translateStatusError);
    m.attr("VERSION") = qs::kVersionString;
    m.attr("FORMAT_VERSION") = std::to_string(qs::kFormatMajor) + "." + std::to_string(qs::kFormatMinor);
    m.def("error_code_name", [](int code) { return std::string(qs::errorCodeName(qs::ErrorCode(code))); }, "code"_a,
          "Short stable name of a libqs error code, e.g. 'checksum-mismatch' for 6.");

    bindMetadata(m);
    nb::class_<Core> core = bindQuadStack(m);
    bindQueries(core);
    bindRender(core);
    bindSurface(core);
}
