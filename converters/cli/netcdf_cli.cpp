#include "netcdf_cli.h"

#include <iostream>
#include <nlohmann/json.hpp>

#include "progress.h"
#include "qs/convert/netcdf.h"

namespace qs::cli {

VolumeInput openNetcdf(const std::string& path, const std::string& variable, uint64_t maxVoxelsPerByte) {
    convert::NetcdfImportOptions o;
    o.variable = variable;
    if (maxVoxelsPerByte) o.maxVoxelsPerByte = maxVoxelsPerByte;
    std::unique_ptr<convert::NetcdfSource> src = unwrap(convert::NetcdfSource::open(path, o));
    for (const std::string& n : src->notes()) std::cerr << "qs: note: " << path << ": " << n << "\n";
    VolumeInput in;
    convert::RawSidecar sc;
    sc.desc = src->desc();
    sc.attributes = src->attributes();
    if (src->georef()) {
        const auto& m = src->georef()->voxelToCrs;
        sc.voxelSize = {std::abs(m[0]), std::abs(m[5]), std::abs(m[10])};
    }
    in.sidecar = sc;
    in.georef = src->georef();
    in.layoutJson = src->layoutJson();
    in.source = std::move(src);
    in.format = "netcdf";
    return in;
}

void writeNetcdfOutput(const VolumeInput& in, const std::string& out, bool progress) {
    std::optional<Georeference> georef = in.georef;
    AttributeTable attributes;
    convert::NetcdfWriteOptions o;
    o.layoutJson = in.layoutJson;
    if (in.sidecar) attributes = in.sidecar->attributes;
    if (in.quadstack) {
        georef = in.quadstack->georef();
        attributes = in.quadstack->attributes();
        const nlohmann::json meta = nlohmann::json::parse(in.quadstack->metadata(), nullptr, false);
        if (meta.is_object() && meta.contains("source") && meta["source"].value("format", "") == "netcdf" &&
            meta["source"].contains("layout"))
            o.layoutJson = meta["source"]["layout"].dump();
    }
    {
        ProgressBar bar("netcdf", "voxels", progress);
        o.progress = bar.callback();
        check(convert::writeNetcdf(out, *in.source, georef, attributes, o));
    }
    const Dims& d = in.source->desc().dims;
    std::cout << "wrote " << out << ": " << d.w << "x" << d.h << "x" << d.d << " "
              << (o.layoutJson.empty() ? "(CF layout)" : "(the layout of the original NetCDF file)") << "\n";
}

}  // namespace qs::cli
