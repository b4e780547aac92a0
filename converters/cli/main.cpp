// qs — the QuadStack command-line tool.
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace qs::cli {
void registerConvert(CLI::App& app);
void registerInfo(CLI::App& app);
void registerQuery(CLI::App& app);
void registerDecode(CLI::App& app);
void registerValidate(CLI::App& app);
void registerGeoref(CLI::App& app);
#ifdef QS_HAVE_GIS
void registerSurface(CLI::App& app);  // qs surface, qs mesh (QS_WITH_GIS)
#endif
void registerGen(CLI::App& app);
void registerDemo(CLI::App& app);
void registerRender(CLI::App& app);
#ifdef QS_HAVE_BENCH
void registerBench(CLI::App& app);  // bench/ (QS_BUILD_BENCH)
#endif
#ifdef QS_HAVE_GL
void registerView(CLI::App& app);  // renderer/ (QS_WITH_GL)
#endif

#ifndef QS_CLI_CORE
namespace {

#ifndef QS_HAVE_BENCH
// The demo's build (./quadstack.sh demo) is configured without the benchmark suite.
constexpr const char* kBenchAbsent = "built without the benchmark suite (QS_BUILD_BENCH=OFF; ./quadstack.sh bench builds it)";
#endif

// The optional parts this build of qs lacks (cmake/QuadStackFeatures.cmake), for --help.
std::string absentFeatures() {
    std::string s;
    auto absent = [&](const char* what, const char* why) { s += std::string("\n  ") + what + ": " + why; };
#ifndef QS_HAVE_VDB
    absent(".vdb inputs and outputs, --to openvdb", QS_VDB_ABSENT);
#endif
#ifndef QS_HAVE_GIS
    absent("qs surface, qs mesh", QS_GIS_ABSENT);
#endif
#ifndef QS_HAVE_NETCDF
    absent(".nc inputs and outputs", QS_NETCDF_ABSENT);
#endif
#ifndef QS_HAVE_EMBREE
    absent("qs render --repr embree", QS_EMBREE_ABSENT);
#endif
#ifndef QS_HAVE_TEXT
    absent("qs render --legend, --scale-bar", QS_TEXT_ABSENT);
#endif
#ifndef QS_HAVE_GL
    absent("qs view, qs render --backend gl", QS_GL_ABSENT);
#endif
#ifndef QS_HAVE_BENCH
    absent("qs bench", kBenchAbsent);
#endif
    (void)absent;
    return s.empty() ? s : "Not in this build:" + s;
}

// The commands of a feature this build lacks stay commands: whatever follows them, they
// fail with one line that names the feature (exit code 2), as every other bad input does.
void registerAbsentCommands(CLI::App& app) {
    struct Absent {
        const char* command;
        const char* feature;
        const char* why;
    };
    const std::vector<Absent> absent = {
#ifndef QS_HAVE_GIS
        {"surface", "GIS", QS_GIS_ABSENT},
        {"mesh", "GIS", QS_GIS_ABSENT},
#endif
#ifndef QS_HAVE_GL
        {"view", "GL", QS_GL_ABSENT},
#endif
#ifndef QS_HAVE_BENCH
        {"bench", "bench", kBenchAbsent},
#endif
    };
    for (const Absent& a : absent) {
        CLI::App* cmd = app.add_subcommand(a.command, std::string("(not in this build: ") + a.why + ")");
        cmd->set_help_flag();  // `qs surface --help` says so too
        cmd->allow_extras();
        cmd->prefix_command();
        const std::string message =
            std::string("qs ") + a.command + " needs the " + a.feature + " feature; this qs was " + a.why;
        cmd->callback([message] { fail(message); });
    }
}

}  // namespace
#endif
}  // namespace qs::cli

int main(int argc, char** argv) {
    using namespace qs::cli;
    CLI::App app{"qs: QuadStack, compact and directly renderable layered volumes"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("qs ") + qs::kVersionString);
#ifdef QS_CLI_CORE
    // The sanitizer build of the CLI tests (tests/cli/sanitized.cmake): the commands that
    // read .qs files, without the converters' libraries.
    for (auto reg : {registerInfo, registerQuery, registerDecode, registerValidate, registerGeoref}) reg(app);
#else
    for (auto reg : {registerConvert, registerInfo, registerQuery, registerDecode, registerValidate, registerGeoref})
        reg(app);
#ifdef QS_HAVE_GIS
    registerSurface(app);
#endif
    for (auto reg : {registerGen, registerDemo, registerRender}) reg(app);
#ifdef QS_HAVE_BENCH
    registerBench(app);
#endif
    registerAbsentCommands(app);
    app.footer(absentFeatures());
#endif
#ifdef QS_HAVE_GL
    registerView(app);
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::cerr << "qs: error: " << e.what() << "\n(run 'qs --help' or 'qs COMMAND --help')\n";
        return kExitBadInput;
    } catch (const CliError& e) {
        std::cerr << "qs: error: " << e.what() << "\n";
        return e.code();
    } catch (const std::bad_alloc&) {
        // A library that allocates by a size read from its input (a NetCDF declaration, a
        // JSON array) ends here when that size is beyond the machine.
        std::cerr << "qs: error: out of memory (the input asks for more memory than is available)\n";
        return kExitBadInput;
    } catch (const nlohmann::json::exception& e) {
        std::cerr << "qs: error: JSON: " << e.what() << "\n";
        return kExitBadInput;
    } catch (const std::exception& e) {
        // Any other exception of a library is bad input too: one line and exit code 2, not
        // std::terminate's abort.
        std::cerr << "qs: error: " << e.what() << "\n";
        return kExitBadInput;
    }
    return 0;
}
