# Optional features: QS_WITH_<NAME> is AUTO (the default: on when its packages are found),
# ON (required: configure fails, naming the missing packages) or OFF. For each feature,
# QS_HAVE_<NAME> says whether it is built and, when it is not, QS_<NAME>_ABSENT says why
# ("QS_WITH_VDB=OFF", "OpenVDB not found (QS_WITH_VDB=AUTO)"); `qs --help` prints it.
#
#   VDB      OpenVDB: .vdb files in and out, the openvdb baseline
#   GIS      GDAL and CGAL: qs surface / qs mesh (GeoTIFF, ESRI ASCII, OpenEXR grids; meshes)
#   NETCDF   netCDF-C: .nc models in and out
#   EMBREE   Embree 3: the B-rep baseline of qs render (--repr embree)
#   GL       OpenGL 4.5 (epoxy, GLFW, Dear ImGui): renderer/, qs view, qs render --backend gl
#   TEXT     FreeType and the DejaVu Sans font: qs render --legend / --scale-bar
#   PYTHON   a Python with nanobind: the bindings (python/)
#
# The core (libqs) needs Threads and xxhash only, whatever is chosen here.

set(QS_FEATURES VDB GIS NETCDF EMBREE GL TEXT PYTHON)
set(QS_FEATURE_VDB_NAME "OpenVDB")
set(QS_FEATURE_VDB_DOC "OpenVDB (.vdb in and out, the openvdb baseline)")
set(QS_FEATURE_GIS_NAME "GDAL and CGAL")
set(QS_FEATURE_GIS_DOC "GDAL and CGAL (qs surface, qs mesh)")
set(QS_FEATURE_NETCDF_NAME "netCDF")
set(QS_FEATURE_NETCDF_DOC "netCDF (.nc in and out)")
set(QS_FEATURE_EMBREE_NAME "Embree")
set(QS_FEATURE_EMBREE_DOC "Embree 3 (qs render --repr embree)")
set(QS_FEATURE_GL_NAME "OpenGL")
set(QS_FEATURE_GL_DOC "OpenGL: epoxy, GLFW, Dear ImGui (renderer/, qs view, qs render --backend gl)")
set(QS_FEATURE_TEXT_NAME "FreeType")
set(QS_FEATURE_TEXT_DOC "FreeType and the DejaVu Sans font (qs render --legend, --scale-bar)")
set(QS_FEATURE_PYTHON_NAME "Python")
set(QS_FEATURE_PYTHON_DOC "a Python with nanobind (the bindings, python/)")

foreach(f IN LISTS QS_FEATURES)
  set(QS_WITH_${f} AUTO CACHE STRING "Build with ${QS_FEATURE_${f}_DOC}: AUTO (when found), ON or OFF")
  set_property(CACHE QS_WITH_${f} PROPERTY STRINGS AUTO ON OFF)
  string(TOUPPER "${QS_WITH_${f}}" _qs_v)
  if(NOT _qs_v MATCHES "^(AUTO|ON|OFF)$")
    message(FATAL_ERROR "QS_WITH_${f}=${QS_WITH_${f}}: expected AUTO, ON or OFF")
  endif()
  set(QS_WITH_${f} "${_qs_v}")
endforeach()

# qs_feature_found(NAME "FOUND_VAR;..." "what is missing"): after the packages of a feature
# were looked for (unless QS_WITH_<NAME> is OFF), sets QS_HAVE_<NAME> (true when every
# FOUND_VAR is) and QS_<NAME>_ABSENT; with QS_WITH_<NAME>=ON and a package missing,
# configure fails.
function(qs_feature_found name found_vars missing)
  set(found ON)
  foreach(v IN LISTS found_vars)
    if(NOT ${v})
      set(found OFF)
    endif()
  endforeach()
  if(QS_WITH_${name} STREQUAL "OFF")
    set(have OFF)
    set(why "built without ${QS_FEATURE_${name}_NAME} (QS_WITH_${name}=OFF)")
  elseif(found)
    set(have ON)
    set(why "")
  elseif(QS_WITH_${name} STREQUAL "ON")
    message(FATAL_ERROR "QS_WITH_${name}=ON, but ${missing} not found: install it, or configure with "
                        "-DQS_WITH_${name}=OFF (or AUTO) to build without ${QS_FEATURE_${name}_DOC}")
  else()
    set(have OFF)
    set(why "built without ${QS_FEATURE_${name}_NAME} (${missing} not found; QS_WITH_${name}=AUTO)")
  endif()
  set(QS_HAVE_${name} ${have} PARENT_SCOPE)
  set(QS_${name}_ABSENT "${why}" PARENT_SCOPE)
  if(have)
    message(STATUS "Feature ${name}: on")
  else()
    message(STATUS "Feature ${name}: off, ${why}")
  endif()
endfunction()

# --- the packages of each feature -------------------------------------------------------
if(NOT QS_WITH_VDB STREQUAL "OFF")
  # OpenVDB's own find module (Debian libopenvdb-dev) sets up TBB, Blosc, Boost and friends.
  qs_add_openvdb_module_path()
  find_package(OpenVDB QUIET)
endif()
qs_feature_found(VDB OpenVDB_FOUND "OpenVDB (libopenvdb-dev)")

if(NOT QS_WITH_GIS STREQUAL "OFF")
  find_package(GDAL CONFIG QUIET)
  find_package(CGAL QUIET)
endif()
qs_feature_found(GIS "GDAL_FOUND;CGAL_FOUND" "GDAL or CGAL (libgdal-dev, libcgal-dev)")

if(NOT QS_WITH_NETCDF STREQUAL "OFF")
  find_package(netCDF CONFIG QUIET)
endif()
qs_feature_found(NETCDF netCDF_FOUND "netCDF (libnetcdf-dev)")

if(NOT QS_WITH_EMBREE STREQUAL "OFF")
  find_package(embree 3 CONFIG QUIET)
endif()
qs_feature_found(EMBREE embree_FOUND "Embree 3 (libembree-dev)")

if(NOT QS_WITH_GL STREQUAL "OFF")
  pkg_check_modules(EPOXY QUIET IMPORTED_TARGET GLOBAL epoxy)
  pkg_check_modules(GLFW QUIET IMPORTED_TARGET GLOBAL glfw3)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET GLOBAL imgui)
endif()
qs_feature_found(GL "EPOXY_FOUND;GLFW_FOUND;IMGUI_FOUND"
                 "epoxy, GLFW or Dear ImGui (libepoxy-dev, libglfw3-dev, libimgui-dev)")

if(NOT QS_WITH_TEXT STREQUAL "OFF")
  find_package(Freetype QUIET)
  # The font file is read at run time: its path is compiled in (qs/convert/overlay.h).
  find_file(QS_FONT_FILE NAMES DejaVuSans.ttf PATHS /usr/share/fonts /usr/local/share/fonts
            PATH_SUFFIXES truetype/dejavu dejavu TTF DOC "The TrueType font of qs render's legend and scale bar")
endif()
qs_feature_found(TEXT "FREETYPE_FOUND;QS_FONT_FILE"
                 "FreeType or the DejaVu Sans font (libfreetype-dev, fonts-dejavu-core)")

# PYTHON is settled in python/CMakeLists.txt (the interpreter and nanobind are found there,
# also for the standalone `pip install ./python`); the sanitizer builds leave AUTO off.

# The compile definitions of a target that tells which features it has: QS_HAVE_<NAME>=1
# for each feature built, QS_<NAME>_ABSENT="built without OpenVDB (QS_WITH_VDB=OFF)" for
# each one that is not.
function(qs_feature_definitions target)
  foreach(f IN LISTS QS_FEATURES)
    if(f STREQUAL "PYTHON")
      continue()  # settled later, in python/
    endif()
    if(QS_HAVE_${f})
      target_compile_definitions(${target} PRIVATE QS_HAVE_${f}=1)
    else()
      target_compile_definitions(${target} PRIVATE "QS_${f}_ABSENT=\"${QS_${f}_ABSENT}\"")
    endif()
  endforeach()
endfunction()
