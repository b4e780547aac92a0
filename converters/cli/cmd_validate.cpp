// qs validate FILE: checksums, structure and the invariant; prints OK or the first
// violation with its error code; exit 0 (valid) or 1 (invalid).
#include <iostream>

#include "cli.h"

namespace qs::cli {

void registerValidate(CLI::App& app) {
    struct Args {
        std::string file;
        unsigned threads = 0;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("validate", "Check a .qs file: checksums, structure, layer ordering");
    cmd->add_option("FILE", a->file, "A .qs file")->required();
    addThreads(cmd, a->threads);
    cmd->callback([a] {
        ReadOptions ro;
        ro.verifyChecksums = true;
        auto q = readFile(a->file, ro);
        Status s = q ? validateInvariant(*q, a->threads) : q.status();
        if (!s) {
            std::cout << a->file << ": INVALID: " << s.toString() << "\n";
            throw CliError(kExitFailedCheck, "validation failed");
        }
        std::cout << a->file << ": OK\n";
    });
}

}  // namespace qs::cli
