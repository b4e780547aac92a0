// qs gen FAMILY OUT: seeded synthetic layered volumes (datasets-gen), written as raw +
// JSON sidecar or straight to .qs, streamed in z-slabs so any size fits in memory.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "qs/bench/process_memory.h"
#include "progress.h"
#include "qs/gen/generate.h"
#include "report.h"

namespace qs::cli {

namespace {

struct GenArgs {
    std::string family, out, type = "u8", preview;
    double scale = 1;
    uint64_t seed = 1;
    std::vector<uint32_t> dims;
    bool list = false, stats = false, verbose = false, json = false;
    unsigned threads = 0;
    ProgressFlag progress;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string dimsText(const Dims& d) {
    return std::to_string(d.w) + "x" + std::to_string(d.h) + "x" + std::to_string(d.d);
}

void printListJson() {
    nlohmann::json all = nlohmann::json::array();
    for (const std::string& name : gen::familyNames()) {
        const gen::FamilyInfo f = unwrap(gen::familyInfo(name));
        all.push_back({{"name", f.name},
                       {"dims", {f.dims.w, f.dims.h, f.dims.d}},
                       {"values", f.valueCount},
                       {"description", f.description}});
    }
    std::cout << all.dump(2) << "\n";
}

void printList() {
    std::cout << "families (dims at --scale 1, values):\n";
    for (const std::string& name : gen::familyNames()) {
        const gen::FamilyInfo f = unwrap(gen::familyInfo(name));
        char head[64];
        std::snprintf(head, sizeof head, "  %-13s %-15s %4u  ", f.name.c_str(), dimsText(f.dims).c_str(), f.valueCount);
        std::cout << head << f.description << "\n";
    }
}

void printStats(const gen::VolumeStats& s, std::optional<uint32_t> nodata) {
    char buf[160];
    std::cout << "stats: " << dimsText(s.dims) << " " << attrTypeName(s.type) << ", " << s.dims.voxels() << " voxels\n";
    std::cout << "  values: " << s.distinctValues << " distinct, " << s.layers << " layers";
    if (nodata) std::cout << " (nodata " << *nodata << " not counted)";
    std::snprintf(buf, sizeof buf, "\n  runs per column: mean %.2f, min %u, max %u\n", s.meanRunsPerColumn,
                  s.minRunsPerColumn, s.maxRunsPerColumn);
    std::cout << buf << "  distinct column sequences: " << s.distinctSequences << "\n"
              << "  sbr: " << s.sbrRuns << " runs, " << humanBytes(s.sbrCompactBytes) << " compact ("
              << formatBpv(s.sbrCompactBytes, s.dims.voxels()) << " bpv)\n";
}

std::string metadataJson(const GenArgs& a, const gen::GenParams& p, const Dims& dims) {
    nlohmann::json m;
    m["creator"] = std::string("qs gen ") + kVersionString;  // no timestamp: same parameters, same file
    m["source"] = {{"format", "generated"},
                   {"family", p.family},
                   {"seed", p.seed},
                   {"dims", {dims.w, dims.h, dims.d}},
                   {"generator_version", gen::kGeneratorVersion}};
    if (a.dims.empty()) m["source"]["scale"] = p.scale;
    return m.dump();
}

void run(const GenArgs& a) {
    if (a.list) {
        if (a.json)
            printListJson();
        else
            printList();
        return;
    }
    if (a.json) fail("--json applies to --list (the families)");
    if (a.family.empty()) fail("missing FAMILY (run 'qs gen --list' for the families)");
    if (a.out.empty() && !a.stats && a.preview.empty()) fail("missing OUT (a .qs or .raw path)");
    gen::GenParams p;
    p.family = a.family;
    p.scale = a.scale;
    p.seed = a.seed;
    p.threads = a.threads;
    p.type = unwrap(parseAttrType(a.type));
    if (!a.dims.empty()) {
        if (a.dims.size() != 3) fail("--dims needs three values W H D");
        p.dims = Dims{a.dims[0], a.dims[1], a.dims[2]};
    }
    const gen::FamilyInfo info = unwrap(gen::familyInfo(p.family));
    const Dims dims = unwrap(gen::resolveDims(p));
    const std::string ext = a.out.empty() ? "" : extensionOf(a.out);
    if (!a.out.empty() && ext != ".qs" && ext != ".raw" && ext != ".bin" && !ext.empty())
        fail("unsupported output format '" + ext + "' for '" + a.out + "' (expected .qs or .raw)");

    const auto t0 = std::chrono::steady_clock::now();
    std::optional<gen::VolumeStats> stats;
    if (a.out.empty()) {
        if (a.stats) stats = unwrap(gen::familyStats(p));
    } else if (ext == ".qs") {
        std::unique_ptr<SlabSource> src = unwrap(gen::makeSource(p));
        SbrOptions so;
        so.threads = a.threads;
        Sbr sbr;
        {
            ProgressBar bar("gen", "voxels", a.progress.enabled());
            ProgressSlabSource counted(*src, bar);
            sbr = unwrap(buildSbr(counted, so));
        }
        const double sbrSeconds = secondsSince(t0);
        BuildOptions bo;
        bo.threads = a.threads;
        BuildStats st;
        QuadStack q = unwrap(buildQuadStack(sbr, bo, &st));
        st.peakMemoryBytes = bench::peakRssBytes();  // of the whole generation so far
        st.secondsSbr = sbrSeconds;
        st.secondsTotal += sbrSeconds;
        q.setAttributes(info.attributes);
        q.setMetadata(metadataJson(a, p, dims));
        check(writeFile(q, a.out));
        if (a.stats) stats = gen::computeStats(sbr, src->desc().nodata);
        if (a.verbose) printBuildStats(std::cout, st);
        char buf[64];
        std::snprintf(buf, sizeof buf, " in %.2f s\n", secondsSince(t0));
        std::cout << "wrote " << a.out << ": " << dimsText(dims) << " " << attrTypeName(p.type) << ", "
                  << humanBytes(st.totalBytes) << " (" << formatBpv(st.totalBytes, st.voxels) << " bpv)" << buf;
    } else {
        std::unique_ptr<SlabSource> src = unwrap(gen::makeSource(p));
        std::optional<SbrBuilder> sbr;
        convert::SlabObserver observer;
        if (a.stats) {
            SbrOptions so;
            so.threads = a.threads;
            sbr.emplace(src->desc(), so);
            observer = [&](const void* data, uint32_t nz) { return sbr->addSlab(data, nz); };
        }
        {
            ProgressBar bar("gen", "voxels", a.progress.enabled());
            ProgressSlabSource counted(*src, bar);
            check(convert::writeRaw(a.out, counted, uint64_t(64) << 20, observer));
        }
        convert::RawSidecar sc;
        sc.desc = src->desc();
        // Voxel size scales with the sampling: a family's model spans the same extent at any dims.
        sc.voxelSize = {info.voxelSize[0] * info.dims.w / dims.w, info.voxelSize[1] * info.dims.h / dims.h,
                        info.voxelSize[2] * info.dims.d / dims.d};
        sc.family = p.family;
        sc.seed = p.seed;
        sc.generatorVersion = gen::kGeneratorVersion;
        sc.attributes = info.attributes;
        check(convert::writeSidecar(a.out + ".json", sc));
        if (sbr) stats = gen::computeStats(unwrap(sbr->finish()), sc.desc.nodata);
        char buf[64];
        std::snprintf(buf, sizeof buf, " in %.2f s\n", secondsSince(t0));
        std::cout << "wrote " << a.out << " (" << dimsText(dims) << " " << attrTypeName(p.type) << ", "
                  << humanBytes(dims.voxels() * attrBytes(p.type)) << ") and " << a.out << ".json" << buf;
    }
    if (stats) printStats(*stats, info.nodata);
    if (!a.preview.empty()) {
        check(gen::writePreview(p, a.preview));
        std::cout << "wrote preview " << a.preview << "\n";
    }
}

}  // namespace

void registerGen(CLI::App& app) {
    auto a = std::make_shared<GenArgs>();
    CLI::App* cmd = app.add_subcommand("gen", "Generate a seeded synthetic layered volume (see --list)");
    cmd->add_option("FAMILY", a->family, "Family: strata, terrain1, terrain2, battery, wing, magnetic, noise, ...");
    cmd->add_option("OUT", a->out, "Output: .qs, or .raw (a .raw.json sidecar is written beside it)");
    cmd->add_flag("--list", a->list, "List the families with their dims and descriptions");
    cmd->add_flag("--json", a->json, "With --list: print the families as JSON");
    cmd->add_option("--scale", a->scale, "Multiply x and y (and z where sensible) of the family's dims")->default_val(1);
    cmd->add_option("--seed", a->seed, "Seed: same family, seed and dims give the same bytes")->default_val(1);
    cmd->add_option("--dims", a->dims, "Dimensions W H D (voxels), instead of --scale")->expected(3);
    cmd->add_option("--type", a->type, "Attribute type: u8, u16 or u32")->default_val("u8");
    cmd->add_flag("--stats", a->stats, "Print layers, values, runs per column, column sequences and SBR size");
    cmd->add_option("--preview", a->preview, "Write a PNG with a vertical and a horizontal slice");
    cmd->add_flag("-v,--verbose", a->verbose, "Print build statistics (.qs output)");
    addThreads(cmd, a->threads);
    addProgressFlags(cmd, a->progress);
    cmd->callback([a] { run(*a); });
}

}  // namespace qs::cli
