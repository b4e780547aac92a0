// QuadStack — atomic replacement of a file, the one protocol of every writer.
//
// An AtomicFile is a temporary file `.NAME.tmp.XXXXXX[SUFFIX]` in the folder of its target
// NAME; commit() fsyncs it, gives it the mode, owner and group of the file it replaces
// (0666 minus the umask for a new file), renames it over the target and fsyncs the
// folder. Readers see the old file or the new one, never a mix; a failed or interrupted
// write leaves the old file as it was.
//
//   - A target that is a symbolic link: the file it points to (after every link) is
//     replaced, and the link stays a link.
//   - A target with several hard links: the path written gets a new file (a new inode);
//     the other names keep the old contents. This is what a rename can do; a writer that
//     must change every name would have to write in place, which is not atomic.
//   - SIGINT, SIGTERM, SIGHUP and SIGQUIT whose action is the default (termination): the
//     temporary files of every live AtomicFile are removed (unlink, async-signal-safe)
//     before the process dies of the signal as it would have (exit status 128 + signal
//     in a shell: 130 for SIGINT, 143 for SIGTERM). A handler installed by the program
//     (Python's SIGINT, say) is left alone: that program unwinds and the destructor
//     removes the file. SIGKILL cannot be caught: see the next point.
//   - Stale temporary files of the same target (`.NAME.tmp.` + 6 characters [+ SUFFIX]),
//     owned by this user and not modified for an hour, are removed when the target is
//     next written: the leftovers of a process killed by SIGKILL or a power loss.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "qs/status.h"

namespace qs {

class AtomicFile {
public:
    // Creates the (empty) temporary file for `target`. `suffix` ends its name (libraries
    // that pick a format by the extension write to it by name). kIoError when the folder
    // is not writable or the target is a folder.
    static Expected<AtomicFile> create(const std::string& target, const std::string& suffix = {});
    AtomicFile(AtomicFile&& other) noexcept;
    AtomicFile& operator=(AtomicFile&& other) noexcept;
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    // Removes the temporary file unless committed.
    ~AtomicFile();

    int fd() const { return mFd; }                           // open for writing
    const std::string& path() const { return mTemp; }       // the temporary file
    const std::string& target() const { return mTarget; }   // the file replaced (links followed)

    // Appends bytes at the file's offset (retries short writes and EINTR).
    Status write(std::span<const uint8_t> bytes);
    // Makes the temporary file the target (see above). The temporary file may have been
    // replaced by a library that writes by name: it is opened again to be synced. After a
    // commit, successful or not, the object owns nothing.
    Status commit();
    // Removes the temporary file now.
    void discard();

private:
    AtomicFile() = default;
    void release();
    std::string mTarget, mTemp;
    int mFd = -1;
    int mSlot = -1;  // in the registry the signal handler cleans
};

}  // namespace qs
