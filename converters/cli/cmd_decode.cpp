// qs decode FILE OUT.raw: the dense volume (and its sidecar), streamed band by band so
// that memory stays bounded whatever the volume's size; of a file of several variables,
// variable 0 or --var NAME.
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "cli.h"
#include "progress.h"
#include "qs/convert/atomic_file.h"

namespace qs::cli {

namespace {

Status writeAll(int fd, const uint8_t* p, size_t n, uint64_t offset, const std::string& path) {
    while (n) {
        const ssize_t k = ::pwrite(fd, p, std::min<size_t>(n, size_t(1) << 30), off_t(offset));
        if (k < 0) {
            if (errno == EINTR) continue;
            return {ErrorCode::kIoError, "cannot write '" + path + "': " + std::strerror(errno)};
        }
        p += k, n -= size_t(k), offset += uint64_t(k);
    }
    return Status::ok();
}

}  // namespace

void registerDecode(CLI::App& app) {
    struct Args {
        std::string file, out, variable;
        unsigned threads = 0;
        uint64_t bandMb = 64;
        ProgressFlag progress;
        bool json = false;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = addFileCommand(app, "decode", "Decode a .qs file to a dense raw volume (+ .raw.json sidecar)",
                                   a->file, "A .qs file");
    cmd->add_option("OUT", a->out, "Output raw file")->required();
    addThreads(cmd, a->threads);
    addVariableOption(cmd, a->variable);
    cmd->add_option("--band-mb", a->bandMb, "Memory for one band of rows being decoded (MB; 0: one row at a time)")->default_val(64);
    addProgressFlags(cmd, a->progress);
    cmd->add_flag("--json", a->json, "Print JSON: {file, output, sidecar, dims, type, nodata, bytes}");
    cmd->callback([a] {
        QuadStack q = openQuadStack(a->file, true, a->variable);
        const Dims& d = q.dims();
        const size_t bytes = attrBytes(q.type());
        auto file = unwrap(convert::AtomicOutput::create(a->out));
        const int fd = ::open(file.path().c_str(), O_WRONLY | O_TRUNC);
        if (fd < 0) fail("cannot open '" + file.path() + "': " + std::strerror(errno));
        // Sized up front: the bands land in place, and a full disk shows before the work.
        const uint64_t total = d.voxels() * bytes;
        if (::ftruncate(fd, off_t(total)) != 0) {
            ::close(fd);
            fail("cannot size '" + a->out + "' to " + std::to_string(total) + " bytes: " + std::strerror(errno));
        }
        ProgressBar bar("decode", "voxels", a->progress.enabled());
        StreamDecodeOptions so;
        so.threads = a->threads;
        so.bandBytes = a->bandMb ? a->bandMb << 20 : 1;
        so.progress = bar.callback();
        const Status s = decodeBands(q, Box{0, 0, 0, d.w, d.h, d.d}, so, [&](const Box& band, const void* data) {
            // Each plane of the band is a run of whole rows of the output's plane.
            const uint64_t rowsBytes = uint64_t(band.y1 - band.y0) * d.w * bytes;
            for (uint32_t z = band.z0; z < band.z1; ++z) {
                const uint64_t offset = (uint64_t(z) * d.h + band.y0) * d.w * bytes;
                QS_RETURN_IF_ERROR(writeAll(fd, static_cast<const uint8_t*>(data) + (z - band.z0) * rowsBytes,
                                            size_t(rowsBytes), offset, a->out));
            }
            return Status::ok();
        });
        bar.finish();
        if (::close(fd) != 0 && s) fail("cannot close '" + file.path() + "': " + std::strerror(errno));
        check(s);
        check(file.commit());
        convert::RawSidecar sc;
        sc.desc = q.desc();
        sc.attributes = q.attributes();
        check(convert::writeSidecar(a->out + ".json", sc));
        if (a->json) {
            std::cout << nlohmann::json{{"file", a->file},
                                        {"output", a->out},
                                        {"sidecar", a->out + ".json"},
                                        {"dims", {d.w, d.h, d.d}},
                                        {"type", std::string(attrTypeName(q.type()))},
                                        {"nodata", q.nodata() ? nlohmann::json(*q.nodata()) : nlohmann::json(nullptr)},
                                        {"bytes", total}}
                             .dump(2)
                      << "\n";
            return;
        }
        std::cout << "wrote " << a->out << " (" << humanBytes(total) << ") and " << a->out << ".json\n";
    });
}

}  // namespace qs::cli
