// The POSIX file layer of the .qs reader and writer: files read through a private
// read-only mapping (queries then read the file in place) and written atomically
// (temporary file, fsync, rename, fsync of the directory).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "container.h"

namespace qs {

using io_detail::parse;

namespace {

std::string errnoText() { return std::strerror(errno); }

struct Mapping {
    void* addr = nullptr;
    size_t size = 0;
    ~Mapping() {
        if (addr && size) munmap(addr, size);
    }
};

}  // namespace

Status writeFileAtomic(const std::string& path, std::span<const uint8_t> bytes) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0) return {ErrorCode::kIoError, "cannot create a temporary file in '" + dir.string() + "': " + errnoText()};
    auto fail = [&](const std::string& what) {
        const std::string msg = what + " '" + std::string(name.data()) + "': " + errnoText();
        ::close(fd);
        ::unlink(name.data());
        return Status(ErrorCode::kIoError, msg);
    };
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, std::min<size_t>(bytes.size() - done, 1 << 30));
        if (n < 0) {
            if (errno == EINTR) continue;
            return fail("cannot write");
        }
        done += size_t(n);
    }
    if (::fchmod(fd, 0644) != 0) return fail("cannot set permissions of");
    if (::fsync(fd) != 0) return fail("cannot fsync");
    if (::close(fd) != 0) {
        ::unlink(name.data());
        return {ErrorCode::kIoError, "cannot close '" + std::string(name.data()) + "': " + errnoText()};
    }
    if (::rename(name.data(), path.c_str()) != 0) {
        const std::string msg = "cannot rename '" + std::string(name.data()) + "' to '" + path + "': " + errnoText();
        ::unlink(name.data());
        return {ErrorCode::kIoError, msg};
    }
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
    return Status::ok();
}

Status writeFile(const QuadStack& q, const std::string& path, const WriteOptions& options) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize(q, options));
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

Expected<QuadStack> readFile(const std::string& path, const ReadOptions& options, FileInfo* info) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status(ErrorCode::kIoError, "cannot open '" + path + "': " + errnoText());
    struct stat sb;
    if (::fstat(fd, &sb) != 0) {
        const std::string e = errnoText();
        ::close(fd);
        return Status(ErrorCode::kIoError, "cannot stat '" + path + "': " + e);
    }
    if (!S_ISREG(sb.st_mode)) {
        ::close(fd);
        return Status(ErrorCode::kIoError, "'" + path + "' is not a regular file");
    }
    auto map = std::make_shared<Mapping>();
    map->size = size_t(sb.st_size);
    if (map->size > 0) {
        void* p = ::mmap(nullptr, map->size, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED) {
            const std::string e = errnoText();
            ::close(fd);
            map->size = 0;
            return Status(ErrorCode::kIoError, "cannot map '" + path + "': " + e);
        }
        map->addr = p;
    }
    ::close(fd);
    std::span<const uint8_t> bytes(static_cast<const uint8_t*>(map->addr), map->size);
    auto q = parse(bytes, options, info, map);
    if (!q) return q.status().withContext("'" + path + "': ");
    return q;
}

}  // namespace qs
