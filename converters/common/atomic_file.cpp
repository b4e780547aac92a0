#include "qs/convert/atomic_file.h"

#include <unistd.h>

#include <filesystem>

namespace qs::convert {

Expected<AtomicOutput> AtomicOutput::create(const std::string& target) {
    QS_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::create(target, std::filesystem::path(target).extension().string()));
    // The library opens the path itself (and some replace the file); the descriptor of
    // the temporary file is not needed.
    return AtomicOutput(target, std::move(file));
}

}  // namespace qs::convert
