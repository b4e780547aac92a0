// qs — the QuadStack command-line tool.
#include <exception>
#include <iostream>
#include <new>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace qs::cli {
void registerConvert(CLI::App& app);
void registerInfo(CLI::App& app);
void registerQuery(CLI::App& app);
void registerDecode(CLI::App& app);
void registerValidate(CLI::App& app);
void registerGeoref(CLI::App& app);
void registerSurface(CLI::App& app);
void registerGen(CLI::App& app);
void registerDemo(CLI::App& app);
void registerRender(CLI::App& app);
void registerBench(CLI::App& app);
#ifdef QS_HAVE_GL
void registerView(CLI::App& app);  // renderer/ (QS_BUILD_RENDERER)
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
    for (auto reg : {registerConvert, registerInfo, registerQuery, registerDecode, registerValidate, registerGeoref,
                     registerSurface, registerGen, registerDemo, registerRender,
                     registerBench})
        reg(app);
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
