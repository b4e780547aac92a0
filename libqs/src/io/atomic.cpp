// AtomicFile (qs/atomic_file.h): temporary file, signal-safe cleanup, rename over the
// target; and the regular-file check of every reader (qs/io.h: openRegularFile).
#include "qs/atomic_file.h"
#include "qs/io.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <mutex>
#include <vector>

namespace qs {

namespace {

namespace fs = std::filesystem;

std::string errnoText() { return std::strerror(errno); }

// --- the registry of live temporary files, cleaned by the signal handler --------------
//
// Fixed storage, so that the handler touches no heap and no lock: a slot is claimed by
// a compare-and-swap, filled, then published (state 2); the handler unlinks the paths of
// published slots. More live temporary files than slots are still written atomically;
// only those past the limit are not removed on a signal.
constexpr int kSlots = 64;
constexpr size_t kPathBytes = 4096;
struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 live
    char path[kPathBytes];
};
Slot gSlots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free);

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

extern "C" void qsAtomicFileSignal(int sig) {
    const int saved = errno;
    for (Slot& s : gSlots)
        if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
    // Die of the signal as without this handler: default action, then the signal again
    // (blocked while the handler runs, delivered when it returns).
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    ::sigaction(sig, &dfl, nullptr);
    ::raise(sig);
    errno = saved;
}

// Installs the handler for the signals whose action is the default (termination); a
// signal that is ignored or handled by the program keeps its disposition.
void installHandlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : kSignals) {
            struct sigaction old {};
            if (::sigaction(sig, nullptr, &old) != 0) continue;
            if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
            struct sigaction sa {};
            sa.sa_handler = qsAtomicFileSignal;
            sigemptyset(&sa.sa_mask);
            for (int other : kSignals) sigaddset(&sa.sa_mask, other);
            sa.sa_flags = 0;
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

int registerTemp(const char* path) {
    const size_t n = std::strlen(path);
    if (n >= kPathBytes) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (gSlots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
            std::memcpy(gSlots[i].path, path, n + 1);
            gSlots[i].state.store(2, std::memory_order_release);
            return i;
        }
    }
    return -1;
}

void unregisterTemp(int slot) {
    if (slot >= 0) gSlots[slot].state.store(0, std::memory_order_release);
}

// Blocks the cleaned signals over a scope: between creating a temporary file and
// registering it, a signal would leave the file behind.
class SignalBlock {
public:
    SignalBlock() {
        sigset_t set;
        sigemptyset(&set);
        for (int sig : kSignals) sigaddset(&set, sig);
        pthread_sigmask(SIG_BLOCK, &set, &mOld);
    }
    ~SignalBlock() { pthread_sigmask(SIG_SETMASK, &mOld, nullptr); }

private:
    sigset_t mOld;
};

// --- paths ----------------------------------------------------------------------------

// The file a write to `path` replaces: symbolic links followed (relative ones against the
// folder of the link), up to 40 of them as the kernel does. A dangling link gives the
// path it points to, which the write then creates.
std::string resolveLinks(std::string path) {
    for (int i = 0; i < 40; ++i) {
        struct stat st;
        if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return path;
        std::vector<char> buf(PATH_MAX + 1);
        const ssize_t n = ::readlink(path.c_str(), buf.data(), buf.size() - 1);
        if (n <= 0) return path;
        const std::string link(buf.data(), size_t(n));
        if (link[0] == '/') {
            path = link;
        } else {
            const fs::path p(path);
            path = ((p.has_parent_path() ? p.parent_path() : fs::path(".")) / link).string();
        }
    }
    return path;
}

std::string folderOf(const std::string& path) {
    const fs::path p(path);
    return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

// 0666 minus the umask: the mode a new file gets from open(2). The umask is read from
// /proc (umask(2) can only be read by changing it, which is not thread-safe).
mode_t newFileMode() {
    static const mode_t mode = [] {
        mode_t mask = 022;
        if (FILE* f = std::fopen("/proc/self/status", "r")) {
            char line[256];
            while (std::fgets(line, sizeof line, f))
                if (std::strncmp(line, "Umask:", 6) == 0) {
                    mask = mode_t(std::strtoul(line + 6, nullptr, 8));
                    break;
                }
            std::fclose(f);
        }
        return mode_t(0666 & ~mask);
    }();
    return mode;
}

// Removes `.NAME.tmp.XXXXXX[SUFFIX]` files of this target that this user owns and that
// nobody has written for an hour: what a SIGKILL or a crash left behind.
void removeStaleTemps(const std::string& dir, const std::string& name, const std::string& suffix) {
    DIR* d = ::opendir(dir.c_str());
    if (!d) return;
    const std::string prefix = "." + name + ".tmp.";
    const time_t cutoff = std::time(nullptr) - 3600;
    while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n.size() != prefix.size() + 6 + suffix.size() || n.compare(0, prefix.size(), prefix) != 0 ||
            n.compare(prefix.size() + 6, std::string::npos, suffix) != 0)
            continue;
        bool random = true;
        for (size_t i = prefix.size(); i < prefix.size() + 6; ++i)
            random = random && std::isalnum(static_cast<unsigned char>(n[i]));
        if (!random) continue;
        const std::string p = (fs::path(dir) / n).string();
        struct stat st;
        if (::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == ::geteuid() && st.st_mtime < cutoff)
            ::unlink(p.c_str());
    }
    ::closedir(d);
}

void syncFolder(const std::string& dir) {
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

}  // namespace

Expected<AtomicFile> AtomicFile::create(const std::string& target, const std::string& suffix) {
    if (target.empty()) return Status(ErrorCode::kInvalidArgument, "empty output path");
    AtomicFile f;
    f.mTarget = resolveLinks(target);
    struct stat st;
    if (::stat(f.mTarget.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        return Status(ErrorCode::kIoError, "'" + target + "' exists and is not a regular file (it is not replaced)");
    const std::string dir = folderOf(f.mTarget);
    const std::string name = fs::path(f.mTarget).filename().string();
    removeStaleTemps(dir, name, suffix);
    installHandlers();
    std::string tmpl = (fs::path(dir) / ("." + name + ".tmp.XXXXXX" + suffix)).string();
    {
        SignalBlock block;
        f.mFd = ::mkostemps(tmpl.data(), int(suffix.size()), O_CLOEXEC);
        if (f.mFd < 0) return Status(ErrorCode::kIoError, "cannot create a temporary file in '" + dir + "': " + errnoText());
        f.mTemp = tmpl;
        f.mSlot = registerTemp(f.mTemp.c_str());
    }
    return f;
}

AtomicFile::AtomicFile(AtomicFile&& o) noexcept
    : mTarget(std::move(o.mTarget)), mTemp(std::move(o.mTemp)), mFd(o.mFd), mSlot(o.mSlot) {
    o.mTemp.clear();
    o.mFd = -1;
    o.mSlot = -1;
}

AtomicFile& AtomicFile::operator=(AtomicFile&& o) noexcept {
    if (this != &o) {
        discard();
        mTarget = std::move(o.mTarget);
        mTemp = std::move(o.mTemp);
        mFd = o.mFd;
        mSlot = o.mSlot;
        o.mTemp.clear();
        o.mFd = -1;
        o.mSlot = -1;
    }
    return *this;
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::release() {
    if (mFd >= 0) ::close(mFd);
    mFd = -1;
    unregisterTemp(mSlot);
    mSlot = -1;
    mTemp.clear();
}

void AtomicFile::discard() {
    if (!mTemp.empty()) ::unlink(mTemp.c_str());
    release();
}

Status AtomicFile::write(std::span<const uint8_t> bytes) {
    if (mFd < 0) return Status(ErrorCode::kIoError, "write to a closed temporary file");
    const uint8_t* p = bytes.data();
    size_t left = bytes.size();
    while (left) {
        const ssize_t n = ::write(mFd, p, std::min<size_t>(left, size_t(1) << 30));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return Status(ErrorCode::kIoError, "cannot write '" + mTemp + "': " + errnoText());
        p += n;
        left -= size_t(n);
    }
    return Status::ok();
}

Status AtomicFile::commit() {
    if (mTemp.empty()) return Status(ErrorCode::kIoError, "commit of a temporary file that is gone");
    auto failed = [&](const std::string& what) {
        const Status s(ErrorCode::kIoError, what + ": " + errnoText());
        discard();
        return s;
    };
    if (mFd >= 0) {
        const int fd = mFd;
        mFd = -1;
        if (::close(fd) != 0) return failed("cannot close '" + mTemp + "'");
    }
    // Opened again by name: a library may have replaced the file it was given.
    const int fd = ::open(mTemp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return failed("cannot open '" + mTemp + "'");
    mode_t mode = newFileMode();
    struct stat old;
    if (::stat(mTarget.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
        mode = old.st_mode & 07777;
        struct stat now;
        if (::fstat(fd, &now) == 0 && (now.st_uid != old.st_uid || now.st_gid != old.st_gid)) {
            // Owner and group as before where this process may set them (root, or a group
            // it belongs to); where it may not, set-id bits are dropped rather than given
            // to a file of another owner.
            if (::fchown(fd, old.st_uid, old.st_gid) != 0 && ::fchown(fd, uid_t(-1), old.st_gid) != 0)
                mode &= ~mode_t(S_ISUID | S_ISGID);
            else if (::fstat(fd, &now) == 0 && now.st_uid != old.st_uid)
                mode &= ~mode_t(S_ISUID);
        }
    }
    if (::fchmod(fd, mode) != 0) {
        const int e = errno;
        ::close(fd);
        errno = e;
        return failed("cannot set the permissions of '" + mTemp + "'");
    }
    if (::fsync(fd) != 0) {
        const int e = errno;
        ::close(fd);
        errno = e;
        return failed("cannot fsync '" + mTemp + "'");
    }
    ::close(fd);
    if (::rename(mTemp.c_str(), mTarget.c_str()) != 0) return failed("cannot rename '" + mTemp + "' to '" + mTarget + "'");
    mTemp.clear();
    release();
    syncFolder(folderOf(mTarget));
    return Status::ok();
}

namespace {

const char* fileKind(mode_t m) {
    if (S_ISDIR(m)) return "a folder";
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

}  // namespace

Expected<int> openRegularFile(const std::string& path, const std::string& what) {
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer forever.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) return Status(ErrorCode::kIoError, "cannot open " + what + " '" + path + "': " + errnoText());
    struct stat sb;
    if (::fstat(fd, &sb) != 0) {
        const std::string e = errnoText();
        ::close(fd);
        return Status(ErrorCode::kIoError, "cannot stat " + what + " '" + path + "': " + e);
    }
    if (!S_ISREG(sb.st_mode)) {
        ::close(fd);
        return Status(ErrorCode::kIoError, what + " '" + path + "' is " + fileKind(sb.st_mode) +
                                               ", not a regular file");
    }
    // Blocking reads again (O_NONBLOCK means nothing for a regular file, but say so).
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    return fd;
}

Status checkRegularFile(const std::string& path, const std::string& what) {
    auto fd = openRegularFile(path, what);
    if (!fd) return fd.status();
    ::close(*fd);
    return Status::ok();
}

// The protocol of qs/io.h's writeFileAtomic, for bytes in memory.
Status writeFileAtomic(const std::string& path, std::span<const uint8_t> bytes) {
    QS_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::create(path));
    QS_RETURN_IF_ERROR(file.write(bytes));
    return file.commit();
}

}  // namespace qs
