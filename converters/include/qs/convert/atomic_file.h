// QuadStack converters — atomic output for libraries that write to a path.
//
// GDAL, OpenEXR, netCDF and CGAL's I/O write files by name, so qs::writeFileAtomic (for
// bytes in memory) does not apply. An AtomicOutput gives them a temporary path in the
// target's folder with the target's extension (drivers choose the format by it); commit()
// fsyncs the file, renames it over the target and fsyncs the folder, the same protocol
// as qs::writeFileAtomic. Destroyed without a commit, it removes the temporary file, so
// a failed write leaves any older target intact and no partial file behind.
#pragma once

#include <string>

#include "qs/status.h"

namespace qs::convert {

class AtomicOutput {
public:
    // Creates the (empty) temporary file; kIoError when the folder is not writable.
    static Expected<AtomicOutput> create(const std::string& target);
    AtomicOutput(AtomicOutput&& other) noexcept;
    AtomicOutput& operator=(AtomicOutput&& other) noexcept;
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;
    ~AtomicOutput();

    const std::string& path() const { return mTemp; }      // where the library writes
    const std::string& target() const { return mTarget; }  // where the file ends up

    // Makes the written file the target (permissions 0644). After a commit, or a failed
    // one, the object owns nothing.
    Status commit();

private:
    AtomicOutput(std::string target, std::string temp) : mTarget(std::move(target)), mTemp(std::move(temp)) {}
    std::string mTarget, mTemp;
};

}  // namespace qs::convert
