#include "qs/convert/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace qs::convert {

namespace {
std::string errnoText() { return std::strerror(errno); }
}  // namespace

Expected<AtomicOutput> AtomicOutput::create(const std::string& target) {
    namespace fs = std::filesystem;
    const fs::path t(target);
    const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
    const std::string ext = t.extension().string();
    const std::string tmpl = (dir / ("." + t.stem().string() + ".tmp.XXXXXX" + ext)).string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const int fd = ::mkstemps(name.data(), int(ext.size()));
    if (fd < 0)
        return Status(ErrorCode::kIoError, "cannot create a temporary file in '" + dir.string() + "': " + errnoText());
    ::close(fd);
    return AtomicOutput(target, std::string(name.data()));
}

AtomicOutput::AtomicOutput(AtomicOutput&& o) noexcept : mTarget(std::move(o.mTarget)), mTemp(std::move(o.mTemp)) {
    o.mTemp.clear();
}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& o) noexcept {
    if (this != &o) {
        if (!mTemp.empty()) ::unlink(mTemp.c_str());
        mTarget = std::move(o.mTarget);
        mTemp = std::move(o.mTemp);
        o.mTemp.clear();
    }
    return *this;
}

AtomicOutput::~AtomicOutput() {
    if (!mTemp.empty()) ::unlink(mTemp.c_str());
}

Status AtomicOutput::commit() {
    const std::string temp = std::move(mTemp);
    mTemp.clear();
    auto failed = [&](const std::string& what) {
        const Status s(ErrorCode::kIoError, what + " '" + temp + "': " + errnoText());
        ::unlink(temp.c_str());
        return s;
    };
    const int fd = ::open(temp.c_str(), O_RDONLY);
    if (fd < 0) return failed("cannot open");
    if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
        ::close(fd);
        return failed("cannot set permissions of or fsync");
    }
    ::close(fd);
    if (::rename(temp.c_str(), mTarget.c_str()) != 0) return failed("cannot rename to '" + mTarget + "'");
    const std::filesystem::path t(mTarget);
    const std::string dir = t.has_parent_path() ? t.parent_path().string() : std::string(".");
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
    return Status::ok();
}

}  // namespace qs::convert
