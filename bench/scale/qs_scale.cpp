// qs_scale: the tiled build at scale, on one machine, with nothing dense held whole.
//
//   qs_scale --family terrain1 --dims 8192 8192 150 --tile 1024 --out big.qs [--verify]
//            [--workers N] [--band-mb MB]
//
// The generator fills one band of tile rows (the tiles that share a y range: full width,
// full depth) at a time; the band's tiles are built `workers` at a time (one thread
// each) and handed to the assembler; the band is then freed. The assembled file gets
// its mipmaps and is written atomically. --verify then maps the file and, band by band,
// decodes every tile (the streaming decoder) and compares it voxel for voxel with the
// generator's band. Prints one JSON object: sizes, seconds per phase, peak resident
// memory (VmHWM) of the build and of the verification, decode rates and a dense copy's
// rate as the baseline of the decode.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "qs/detail/parallel.h"
#include "qs/gen/generate.h"
#include "qs/qs.h"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

uint64_t peakRss() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
    return 0;
}
void resetPeak() {
    std::ofstream f("/proc/self/clear_refs");
    if (f) f << "5";
}

[[noreturn]] void die(const std::string& m) {
    std::fprintf(stderr, "qs_scale: %s\n", m.c_str());
    std::exit(2);
}
void check(const qs::Status& s) {
    if (!s) die(s.message());
}
template <typename T>
T unwrap(qs::Expected<T> e) {
    if (!e) die(e.status().message());
    return std::move(e).value();
}

}  // namespace

int main(int argc, char** argv) {
    qs::gen::GenParams p;
    p.family = "terrain1";
    uint32_t tile = 1024;
    unsigned workers = 2;
    std::string out;
    bool verify = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] {
            if (i + 1 >= argc) die("missing value after " + a);
            return std::string(argv[++i]);
        };
        if (a == "--family") p.family = next();
        else if (a == "--dims") {
            const uint32_t w = std::stoul(next()), h = std::stoul(next()), d = std::stoul(next());
            p.dims = qs::Dims{w, h, d};
        } else if (a == "--seed") p.seed = std::stoull(next());
        else if (a == "--tile") tile = std::stoul(next());
        else if (a == "--workers") workers = std::stoul(next());
        else if (a == "--out") out = next();
        else if (a == "--verify") verify = true;
        else die("unknown option " + a);
    }
    if (out.empty()) die("--out FILE is required");
    p.threads = workers;
    const qs::Dims dims = unwrap(qs::gen::resolveDims(p));
    const qs::gen::FamilyInfo info = unwrap(qs::gen::familyInfo(p.family));
    qs::VolumeDesc desc{dims, p.type, info.nodata};
    const qs::TileGrid grid = unwrap(qs::tileGrid(dims, tile));
    // Bands: the tiles grouped by their y range (the grid's order is breadth-first).
    std::map<std::pair<uint32_t, uint32_t>, std::vector<uint64_t>> bands;
    for (uint64_t t = 0; t < grid.tiles.size(); ++t)
        bands[{grid.tiles[t].y0, grid.tiles[t].h}].push_back(t);

    resetPeak();
    const auto t0 = Clock::now();
    double genSeconds = 0, tileSeconds = 0;
    qs::TileAssembler assembler(desc, grid);
    std::mutex mu;
    uint64_t bandsDone = 0;
    for (const auto& [key, tiles] : bands) {
        const auto tg = Clock::now();
        const qs::Box bandBox{0, key.first, 0, dims.w, key.first + key.second, dims.d};
        qs::Volume band = unwrap(qs::gen::generateBox(p, bandBox));
        genSeconds += since(tg);
        const auto tb = Clock::now();
        std::vector<qs::Status> errors(tiles.size());
        qs::detail::parallelFor(tiles.size(), workers, [&](uint64_t j) {
            const qs::layout::Rect& r = grid.tiles[tiles[j]];
            qs::VolumeDesc td = desc;
            td.dims = {r.w, r.h, dims.d};
            auto v = qs::Volume::create(td);
            if (!v) {
                errors[j] = v.status();
                return;
            }
            for (uint32_t z = 0; z < dims.d; ++z)
                for (uint32_t y = 0; y < r.h; ++y)
                    std::memcpy(v->data() + (uint64_t(z) * r.h + y) * r.w,
                                band.data() + (uint64_t(z) * key.second + y) * dims.w + r.x0, r.w);
            qs::BuildOptions bo;
            bo.threads = 1;
            auto bytes = qs::buildTile(v->view(), bo);
            if (!bytes) {
                errors[j] = bytes.status();
                return;
            }
            std::lock_guard<std::mutex> lock(mu);
            errors[j] = assembler.add(tiles[j], std::move(*bytes));
        });
        for (const auto& e : errors) check(e);
        tileSeconds += since(tb);
        std::fprintf(stderr, "\rbuild: band %llu/%zu", (unsigned long long)++bandsDone, bands.size());
    }
    std::fprintf(stderr, "\n");
    const auto ta = Clock::now();
    qs::QuadStack q = unwrap(assembler.finish());
    const double assembleSeconds = since(ta);
    const auto tm = Clock::now();
    qs::MipmapOptions mo;
    mo.threads = workers;
    q.setMipmaps(unwrap(qs::buildMipmaps(q, mo)));
    const double mipSeconds = since(tm);
    const auto tw = Clock::now();
    check(qs::writeFile(q, out));
    const double writeSeconds = since(tw);
    const double buildSeconds = since(t0);
    const uint64_t buildPeak = peakRss();
    const uint64_t coreBytes = q.coreBytes();
    q = qs::QuadStack();

    std::printf("{\"family\": \"%s\", \"dims\": [%u, %u, %u], \"voxels\": %llu, \"tile\": %u, \"tiles\": %zu, "
                "\"workers\": %u, \"core_bytes\": %llu, \"bpv\": %.4f,\n",
                p.family.c_str(), dims.w, dims.h, dims.d, (unsigned long long)dims.voxels(), tile, grid.tiles.size(),
                workers, (unsigned long long)coreBytes, double(coreBytes) * 8 / double(dims.voxels()));
    std::printf(" \"build_seconds\": %.2f, \"generate_seconds\": %.2f, \"tile_build_seconds\": %.2f, "
                "\"assemble_seconds\": %.2f, \"mipmap_seconds\": %.2f, \"write_seconds\": %.2f, "
                "\"build_peak_rss_bytes\": %llu",
                buildSeconds, genSeconds, tileSeconds, assembleSeconds, mipSeconds, writeSeconds,
                (unsigned long long)buildPeak);
    if (verify) {
        resetPeak();
        const qs::QuadStack m = unwrap(qs::readFile(out));
        double decodeSeconds = 0, regenSeconds = 0, copySeconds = 0;
        uint64_t mismatches = 0, voxels = 0;
        for (const auto& [key, tiles] : bands) {
            const auto tg = Clock::now();
            const qs::Box bandBox{0, key.first, 0, dims.w, key.first + key.second, dims.d};
            qs::Volume band = unwrap(qs::gen::generateBox(p, bandBox));
            regenSeconds += since(tg);
            // Baseline: a dense copy of the same bytes (what a decode cannot beat).
            {
                std::vector<uint8_t> copy(band.byteSize());
                const auto tc = Clock::now();
                std::memcpy(copy.data(), band.data(), copy.size());
                copySeconds += since(tc);
            }
            std::vector<uint8_t> buf(band.byteSize());
            const auto td = Clock::now();
            check(qs::decodeBoxTiled(m, bandBox, buf.data(), buf.size(), workers));
            decodeSeconds += since(td);
            for (uint64_t t : tiles) {
                const qs::layout::Rect& r = grid.tiles[t];
                for (uint32_t z = 0; z < dims.d; ++z)
                    for (uint32_t y = 0; y < r.h; ++y) {
                        const uint64_t o = (uint64_t(z) * key.second + y) * dims.w + r.x0;
                        if (std::memcmp(buf.data() + o, band.data() + o, r.w) != 0)
                            for (uint32_t x = 0; x < r.w; ++x) mismatches += buf[o + x] != band.data()[o + x];
                    }
            }
            voxels += bandBox.dims().voxels();
        }
        std::printf(",\n \"verify_voxels\": %llu, \"verify_mismatches\": %llu, \"verify_peak_rss_bytes\": %llu, "
                    "\"decode_seconds\": %.2f, \"decode_voxels_per_second\": %.4g, \"dense_copy_voxels_per_second\": %.4g, "
                    "\"regenerate_seconds\": %.2f",
                    (unsigned long long)voxels, (unsigned long long)mismatches, (unsigned long long)peakRss(),
                    decodeSeconds, double(voxels) / decodeSeconds, double(voxels) / copySeconds, regenSeconds);
        if (mismatches) {
            std::printf("}\n");
            return 1;
        }
    }
    std::printf("}\n");
    return 0;
}
