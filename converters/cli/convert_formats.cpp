// qs convert — .vdb in and out, baseline representation files (--to and as inputs).
#include "convert_formats.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "qs/convert/representation.h"
#include "report.h"

namespace qs::cli {

namespace {

// A slab source over a baseline representation: boxes of planes where it has random
// access, else (zstd, xz) one full decode on the first read.
class RepresentationSlabSource final : public SlabSource {
public:
    explicit RepresentationSlabSource(std::unique_ptr<convert::Representation> r) : mRep(std::move(r)) {}
    const VolumeDesc& desc() const override { return mRep->desc(); }
    Status read(uint32_t z0, uint32_t nz, void* out) override {
        const Dims& d = mRep->dims();
        const Box box{0, 0, z0, d.w, d.h, z0 + nz};
        const size_t bytes = size_t(box.dims().voxels() * attrBytes(mRep->desc().type));
        if (mRep->supportsRandomAccess()) return mRep->decodeBoxInto(box, out, bytes);
        if (!mFull) {
            auto v = mRep->decode();
            if (!v) return v.status();
            mFull = std::move(*v);
        }
        std::memcpy(out, mFull->data() + uint64_t(z0) * d.columns() * attrBytes(mRep->desc().type), bytes);
        return Status::ok();
    }

private:
    std::unique_ptr<convert::Representation> mRep;
    std::optional<Volume> mFull;
};

// The representation a file's first bytes name, or "" when they name none.
std::string sniffRepresentation(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    uint8_t head[16] = {};
    f.read(reinterpret_cast<char*>(head), sizeof head);
    auto name = convert::identifyRepresentation(std::span(head, size_t(f.gcount())));
    if (!name && std::memcmp(head, "\x89QSBL", 5) == 0) fail("'" + path + "': " + name.status().message());
    return name ? *name : std::string();
}

}  // namespace

void VdbOptions::add(CLI::App* cmd) {
    cmd->add_option("--grid", grid,
                    "VDB input: the grid to read (default: the first integer grid); VDB output: the grid's name "
                    "(default: the input grid's name, else 'attribute')");
    cmd->add_option("--quantize", quantize,
                    "VDB input: map grid values x in [LO, HI] to v = round((x - LO) / (HI - LO) * M) clamped to [0, M], "
                    "M the maximum of --type (default u16); 'auto' takes LO, HI from the grid. Needed for float grids")
        ->type_name("LO:HI|auto");
    cmd->add_option("--inactive", inactive,
                    "VDB input: the value of every inactive voxel (default: the value OpenVDB stores for it, "
                    "the background outside any node)");
}

convert::VdbReadOptions VdbOptions::readOptions(const RawInputOptions& raw) const {
    convert::VdbReadOptions o;
    o.grid = grid;
    if (!raw.type.empty()) o.type = unwrap(parseAttrType(raw.type));
    o.inactiveValue = inactive;
    if (quantize == "auto") {
        o.quantize = convert::VdbQuantize{};
    } else if (!quantize.empty()) {
        const size_t colon = quantize.find(':');
        convert::VdbQuantize q;
        q.fromGrid = false;
        try {
            if (colon == std::string::npos) throw std::invalid_argument("no colon");
            size_t used = 0;
            q.lo = std::stod(quantize.substr(0, colon), &used);
            if (used != colon) throw std::invalid_argument("junk");
            const std::string hi = quantize.substr(colon + 1);
            q.hi = std::stod(hi, &used);
            if (used != hi.size()) throw std::invalid_argument("junk");
        } catch (const std::exception&) {
            fail("--quantize must be LO:HI (two numbers) or auto, got '" + quantize + "'");
        }
        if (!(q.lo < q.hi)) fail("--quantize LO:HI needs LO < HI, got '" + quantize + "'");
        o.quantize = q;
    }
    return o;
}

bool openOtherFormat(const std::string& path, const RawInputOptions& raw, const VdbOptions& vdb, VolumeInput& in) {
    const std::string kind = extensionOf(path) == ".vdb" ? "openvdb" : sniffRepresentation(path);
    if (kind != "openvdb" && (!vdb.quantize.empty() || vdb.inactive))
        fail("--quantize and --inactive apply to .vdb inputs, and '" + path + "' is not one");
    if (kind.empty()) return false;
    if (kind == "openvdb") {
#ifndef QS_HAVE_VDB
        (void)raw;
        fail("input '" + path + "': .vdb files need OpenVDB, and this qs was " QS_VDB_ABSENT);
#else
        convert::VdbVolumeInfo info;
        in.source = unwrap(convert::openVdb(path, vdb.readOptions(raw), &info));
        convert::RawSidecar sc;
        sc.desc = info.desc;
        sc.voxelSize = info.voxelSize;
        in.sidecar = sc;
        in.vdb = info;
        in.format = "vdb";
        return true;
#endif
    }
    in.source = std::make_unique<RepresentationSlabSource>(unwrap(convert::readRepresentation(path)));
    in.format = kind;
    return true;
}

void addFormatOptions(CLI::App* cmd, FormatOptions& o) {
    o.vdb.add(cmd);
    std::string names;
    for (std::string_view n : convert::representationNames())
        if (n != "quadstack") names += (names.empty() ? "" : ", ") + std::string(n);
    cmd->add_option("--to", o.to,
                    "Write OUT as a baseline representation, whatever its extension: " + names +
                        " (openvdb writes a .vdb file; the others a file with a 64-byte header, magic \\x89QSBL)")
        ->type_name("NAME");
}

namespace {

std::string dimsText(const VolumeDesc& d) {
    return std::to_string(d.dims.w) + "x" + std::to_string(d.dims.h) + "x" + std::to_string(d.dims.d) + " " +
           std::string(attrTypeName(d.type));
}

}  // namespace

bool writeOtherFormat(const std::string& out, VolumeInput& in, const FormatOptions& o, unsigned threads, bool verbose) {
    const std::string ext = extensionOf(out);
    if (o.to.empty() && ext != ".vdb") return false;
    if (o.to == "quadstack") fail("--to quadstack: write a .qs file instead (qs convert IN OUT.qs)");
#ifndef QS_HAVE_VDB
    if (o.to == "openvdb" || (o.to.empty() && ext == ".vdb"))
        fail("output '" + out + "': .vdb files need OpenVDB, and this qs was " QS_VDB_ABSENT);
#endif
    const Volume v = unwrap(readAll(*in.source));
    const uint64_t voxels = v.dims().voxels();
    if (!o.to.empty() && o.to != "openvdb") {
        convert::RepresentationOptions ro;
        ro.threads = threads;
        auto rep = unwrap(convert::makeRepresentation(o.to, ro));
        check(rep->build(v.view()));
        check(rep->save(out));
        const uint64_t file = std::filesystem::file_size(out);
        char secs[32];
        std::snprintf(secs, sizeof secs, "%.3f", rep->buildSeconds());
        std::cout << "wrote " << out << ": " << rep->name() << " " << dimsText(v.desc()) << ", " << humanBytes(file)
                  << " (" << formatBpv(file, voxels) << " bpv on disk, " << formatBpv(rep->memoryBytes(), voxels)
                  << " bpv in memory), built in " << secs << " s\n";
        return true;
    }
#ifdef QS_HAVE_VDB
    convert::VdbWriteOptions wo;
    wo.gridName = !o.vdb.grid.empty() ? o.vdb.grid : in.vdb ? in.vdb->grid : wo.gridName;
    if (in.sidecar) wo.voxelSize = in.sidecar->voxelSize;
    convert::VdbWriteInfo info;
    check(convert::writeVdb(out, v.view(), wo, &info));
    std::cout << "wrote " << out << ": grid '" << wo.gridName << "' (Int32Grid) " << dimsText(v.desc()) << ", "
              << info.activeVoxels << " active voxels (background " << info.background << "), "
              << humanBytes(info.fileBytes) << " (" << formatBpv(info.fileBytes, voxels) << " bpv on disk, "
              << formatBpv(info.memoryBytes, voxels) << " bpv in memory)\n";
    if (verbose && in.vdb) std::cout << "read grid '" << in.vdb->grid << "': " << in.vdb->mapping << "\n";
#else
    (void)verbose;
#endif
    return true;
}

}  // namespace qs::cli
