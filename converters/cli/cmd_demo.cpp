// qs demo: the main job on the embedded default dataset, end to end.
//
// Generates the default synthetic strata volume, converts it to QuadStack, compares its
// size with the dense grid and the SBR, writes and maps the file, samples points and a
// column, and proves the round trip lossless voxel for voxel.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>

#include "cli.h"
#include "qs/bench/process_memory.h"
#include "qs/gen/generate.h"
#include "report.h"
#include "world.h"

namespace qs::cli {

namespace {

struct DemoArgs {
    std::string family = "strata";
    double scale = 1.0;
    uint64_t seed = 1;
    std::string out = "demo-output";
    unsigned threads = 0;
    bool json = false;
};

// printf to std::cout (so that --json's capture of std::cout takes every line).
template <typename... T>
void say(const char* format, T... args) {
    char buf[512];
    std::snprintf(buf, sizeof buf, format, args...);
    std::cout << buf;
}

double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void row(const char* name, uint64_t bytes, uint64_t voxels, uint64_t denseBytes) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-28s %12s  %8.4f bpv  %7.1fx smaller than dense\n", name,
                  humanBytes(bytes).c_str(), double(bytes) * 8.0 / double(voxels), double(denseBytes) / double(bytes));
    std::cout << buf;
}

std::string nameOf(const QuadStack& q, uint32_t v) {
    const AttributeInfo* a = q.attributes().find(v);
    return a && !a->name.empty() ? a->name : std::string("(value ") + std::to_string(v) + ")";
}

void run(const DemoArgs& a, nlohmann::json& j) {
    gen::GenParams gp;
    gp.family = a.family;
    gp.scale = a.scale;
    gp.seed = a.seed;
    auto t0 = std::chrono::steady_clock::now();
    Volume v = unwrap(gen::generate(gp));
    const double genSeconds = seconds(t0);
    const Dims& d = v.dims();
    const uint64_t voxels = d.voxels(), dense = v.byteSize();
    std::cout << "QuadStack demo: family '" << a.family << "', seed " << a.seed << ", " << d.w << "x" << d.h << "x"
              << d.d << " " << attrTypeName(v.type()) << " (" << voxels << " voxels), generated in "
              << int(genSeconds * 1000) << " ms\n\n";
    j["family"] = a.family;
    j["seed"] = a.seed;
    j["dims"] = {d.w, d.h, d.d};
    j["type"] = std::string(attrTypeName(v.type()));
    j["voxels"] = voxels;

    SbrOptions so;
    so.threads = a.threads;
    t0 = std::chrono::steady_clock::now();
    Sbr sbr = unwrap(buildSbr(v.view(), so));
    const double sbrSeconds = seconds(t0);
    BuildOptions bo;
    bo.threads = a.threads;
    BuildStats st;
    bench::resetPeakRss();
    QuadStack built = unwrap(buildQuadStack(v.view(), bo, &st));
    st.peakMemoryBytes = bench::peakRssBytes();
    const gen::FamilyInfo info = unwrap(gen::familyInfo(a.family));
    built.setAttributes(info.attributes);

    std::filesystem::create_directories(a.out);
    const std::string path = (std::filesystem::path(a.out) / (a.family + ".qs")).string();
    check(writeFile(built, path));
    const uint64_t fileBytes = std::filesystem::file_size(path);
    QuadStack q = openQuadStack(path);  // mapped: everything below runs on the file's bytes
    check(validateInvariant(q, a.threads));

    std::cout << "Size (lossless):\n";
    row("dense grid", dense, voxels, dense);
    row("SBR (runs per column)", sbr.compactBytes(), voxels, dense);
    row("QuadStack (in memory)", st.totalBytes, voxels, dense);
    row("QuadStack file", fileBytes, voxels, dense);
    j["bytes"] = {{"dense", dense}, {"sbr", sbr.compactBytes()}, {"quadstack_memory", st.totalBytes}, {"file", fileBytes}};
    j["file"] = path;
    j["build"] = {{"sbr_seconds", sbrSeconds},     {"quadstack_seconds", st.secondsTotal},
                  {"nodes", st.nodes},             {"intervals", st.intervals},
                  {"heightfields", st.heightfields}, {"peak_memory_bytes", st.peakMemoryBytes}};
    say("\nBuild: SBR %.1f ms; QuadStack %.1f ms (%.0f M voxels/s): %llu nodes, %llu intervals, %llu "
                "heightfields\n       written to %s\n\n",
                sbrSeconds * 1e3, st.secondsTotal * 1e3, double(voxels) / st.secondsTotal / 1e6,
                (unsigned long long)st.nodes, (unsigned long long)st.intervals, (unsigned long long)st.heightfields,
                path.c_str());

    std::cout << "Point samples (x, y, z) -> value, checked against the dense grid:\n";
    std::mt19937_64 rng(a.seed);
    for (int i = 0; i < 6; ++i) {
        const uint32_t x = uint32_t(rng() % d.w), y = uint32_t(rng() % d.h), z = uint32_t(rng() % d.d);
        const uint32_t got = unwrap(q.sample(x, y, z)), want = v.at(x, y, z);
        say("  (%4u, %4u, %4u) -> %3u %-22s %s\n", x, y, z, got, nameOf(q, got).c_str(),
                    got == want ? "ok" : "MISMATCH");
        j["samples"].push_back({{"x", x}, {"y", y}, {"z", z}, {"value", got}, {"unit", nameOf(q, got)}, {"ok", got == want}});
        if (got != want) fail("sample mismatch at (" + std::to_string(x) + ", " + std::to_string(y) + ", " +
                              std::to_string(z) + ")", kExitFailedCheck);
    }

    const uint32_t cx = d.w / 2, cy = d.h / 2;
    std::vector<ColumnRun> runs;
    check(q.column(cx, cy, runs));
    std::cout << "\nColumn (" << cx << ", " << cy << "), top-down (a virtual borehole):\n"
              << "  value  bottom     top  thickness  unit\n";
    j["column"] = {{"x", cx}, {"y", cy}, {"runs", nlohmann::json::array()}};
    for (auto it = runs.rbegin(); it != runs.rend(); ++it) {
        say("  %5u %7u %7u %10u  %s\n", it->value, it->bottom, it->top, it->top - it->bottom,
                    nameOf(q, it->value).c_str());
        j["column"]["runs"].push_back(
            {{"value", it->value}, {"bottom", it->bottom}, {"top", it->top}, {"unit", nameOf(q, it->value)}});
    }

    t0 = std::chrono::steady_clock::now();
    Volume back = unwrap(q.decode(a.threads));
    const double decodeSeconds = seconds(t0);
    const auto diff = firstDifference(v.view(), back.view());
    if (diff) fail("round trip differs at voxel " + std::to_string(*diff), kExitFailedCheck);
    j["round_trip"] = {{"decode_seconds", decodeSeconds}, {"lossless", true}};
    say("\nRound trip: decoded all %llu voxels in %.1f ms; every voxel equals the input: lossless.\n",
                (unsigned long long)voxels, decodeSeconds * 1e3);
}

}  // namespace

void registerDemo(CLI::App& app) {
    auto a = std::make_shared<DemoArgs>();
    CLI::App* cmd = app.add_subcommand("demo", "Generate the default strata volume, convert, query, prove lossless");
    cmd->add_option("--family", a->family, "Dataset family (see 'qs gen --list')")->default_val("strata");
    cmd->add_option("--scale", a->scale, "Scale of the family's default size")->default_val(1.0);
    cmd->add_option("--seed", a->seed, "Generator seed")->default_val(1);
    cmd->add_option("--out", a->out, "Folder for the .qs file")->default_val("demo-output");
    addThreads(cmd, a->threads);
    cmd->add_flag("--json", a->json,
                  "Print JSON: {family, dims, bytes {dense, sbr, quadstack_memory, file}, build, samples, column, "
                  "round_trip} instead of the text");
    cmd->callback([a] {
        nlohmann::json j = nlohmann::json::object();
        if (!a->json) return run(*a, j);
        captureStdout([&] { run(*a, j); });
        std::cout << j.dump(2) << "\n";
    });
}

}  // namespace qs::cli
