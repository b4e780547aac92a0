// qs — the QuadStack command-line tool.
#include <iostream>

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
    for (auto reg : {registerConvert, registerInfo, registerQuery, registerDecode, registerValidate, registerGeoref,
                     registerSurface, registerGen, registerDemo, registerRender,
                     registerBench})
        reg(app);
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
    }
    return 0;
}
