// qs validate FILE: checksums, structure, the invariant and, when present, the min-max
// mipmaps (every texel against the heights of its footprint); prints OK or the first
// violation with its error code and where it is; exit 0 (valid) or 1 (invalid).
#include <iostream>

#include "cli.h"

namespace qs::cli {

void registerValidate(CLI::App& app) {
    struct Args {
        std::string file;
        unsigned threads = 0;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = app.add_subcommand("validate", "Check a .qs file: checksums, structure, layer ordering, mipmaps");
    cmd->add_option("FILE", a->file, "A .qs file")->required();
    addThreads(cmd, a->threads);
    cmd->callback([a] {
        ReadOptions ro;
        ro.verifyChecksums = true;
        auto q = readFile(a->file, ro);
        Status s = q ? validateInvariant(*q, a->threads) : q.status();
        // The min-max mipmaps, when the file has them: every texel against its footprint.
        if (s && !q->sections().mipmaps.empty()) s = verifyMipmaps(*q);
        if (!s) {
            std::cout << a->file << ": INVALID: " << s.toString() << "\n";
            throw CliError(kExitFailedCheck, "validation failed");
        }
        std::cout << a->file << ": OK\n";
    });
}

}  // namespace qs::cli
