// QuadStack converters — atomic output for libraries that write to a path.
//
// GDAL, OpenEXR, netCDF and CGAL's I/O write files by name, so qs::writeFileAtomic (for
// bytes in memory) does not apply. An AtomicOutput gives them a temporary path in the
// target's folder ending in the target's extension (drivers choose the format by it);
// commit() makes it the target. It is a qs::AtomicFile (qs/atomic_file.h): the same
// protocol as every writer of the project, so the target keeps its mode, owner and group,
// a symbolic link is followed, SIGINT/SIGTERM remove the temporary file, and stale ones
// are cleaned up. Destroyed without a commit, it removes the temporary file, so a failed
// write leaves any older target intact and no partial file behind.
#pragma once

#include <string>

#include "qs/atomic_file.h"
#include "qs/status.h"

namespace qs::convert {

class AtomicOutput {
public:
    // Creates the (empty) temporary file; kIoError when the folder is not writable.
    static Expected<AtomicOutput> create(const std::string& target);

    const std::string& path() const { return mFile.path(); }    // where the library writes
    const std::string& target() const { return mTarget; }       // where the file ends up

    // Makes the written file the target. After a commit, or a failed one, the object
    // owns nothing.
    Status commit() { return mFile.commit(); }

private:
    AtomicOutput(std::string target, AtomicFile file) : mTarget(std::move(target)), mFile(std::move(file)) {}
    std::string mTarget;
    AtomicFile mFile;
};

}  // namespace qs::convert
