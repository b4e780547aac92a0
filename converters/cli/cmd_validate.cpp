// qs validate FILE: checksums, structure, the invariant and, when present, the min-max
// mipmaps (every texel against the heights of its footprint); prints OK or the first
// violation with its error code and where it is; exit 0 (valid) or 1 (invalid).
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"

namespace qs::cli {

void registerValidate(CLI::App& app) {
    struct Args {
        std::string file;
        unsigned threads = 0;
        uint64_t maxWorkPerByte = kDefaultValidationWorkPerByte;
        bool json = false;
    };
    auto a = std::make_shared<Args>();
    CLI::App* cmd = addFileCommand(app, "validate", "Check a .qs file: checksums, structure, layer ordering, mipmaps",
                                   a->file, "A .qs file");
    addThreads(cmd, a->threads);
    cmd->add_option("--max-work-per-byte", a->maxWorkPerByte,
                    "Bound of the invariant check: columns under varying tops per byte of the core sections (a "
                    "tiny file cannot declare hours of work; raise it for a trusted file)")
        ->default_val(kDefaultValidationWorkPerByte);
    cmd->add_flag("--json", a->json,
                  "Print JSON: {file, valid, error: {code, name, message} or null} (exit codes unchanged)");
    cmd->callback([a] {
        ReadOptions ro;
        ro.verifyChecksums = true;
        ro.maxValidationWorkPerByte = a->maxWorkPerByte;
        // Every variable of a file of several (load checks of each tree, then full
        // validation of each in order: the invariant, then the min-max mipmaps, every
        // texel against its footprint).
        auto q = readDataset(a->file, ro);
        // A file that cannot be read (missing, a FIFO) is a usage error, not an invalid file.
        if (!q && q.status().code() == ErrorCode::kIoError) fail(q.status());
        Status s = q ? validateDataset(*q, a->threads, a->maxWorkPerByte) : q.status();
        // Over the work bound, the file was not judged: exit 2 with how to go on.
        if (q && s.code() == ErrorCode::kLimitExceeded) fail(s.withContext("'" + a->file + "': "));
        if (a->json) {
            nlohmann::json error = nullptr;
            if (!s)
                error = {{"code", int(s.code())}, {"name", std::string(errorCodeName(s.code()))}, {"message", s.message()}};
            nlohmann::json j{{"file", a->file}, {"valid", bool(s)}, {"error", error}};
            if (q && q->variables.size() > 1) {
                nlohmann::json names = nlohmann::json::array();
                for (const Variable& v : q->variables) names.push_back(v.name);
                j["variables"] = names;
            }
            std::cout << j.dump(2) << "\n";
            if (!s) throw CliError(kExitFailedCheck, "validation failed");
            return;
        }
        if (!s) {
            std::cout << a->file << ": INVALID: " << s.toString() << "\n";
            throw CliError(kExitFailedCheck, "validation failed");
        }
        std::cout << a->file << ": OK";
        if (q->variables.size() > 1) std::cout << " (" << q->variables.size() << " variables: " << q->names() << ")";
        std::cout << "\n";
    });
}

}  // namespace qs::cli
