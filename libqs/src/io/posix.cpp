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
#include <vector>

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

Status writeFile(const QuadStack& q, const std::string& path, const WriteOptions& options) {
    QS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, serialize(q, options));
    return writeFileAtomic(path, bytes).withContext("writing '" + path + "': ");
}

Expected<io_detail::FileBytes> io_detail::loadFile(const std::string& path, const ReadOptions& options) {
    // Non-blocking open and fstat before any read (openRegularFile): a FIFO is refused
    // instead of waited on.
    QS_ASSIGN_OR_RETURN(const int fd, openRegularFile(path, "file"));
    struct stat sb;
    if (::fstat(fd, &sb) != 0) {
        const std::string e = errnoText();
        ::close(fd);
        return Status(ErrorCode::kIoError, "cannot stat '" + path + "': " + e);
    }
    if (!options.mapFile) {
        // Read into 8-byte aligned memory once: truncating the file later cannot fault a query.
        auto copy = std::make_shared<std::vector<uint64_t>>();
        try {
            copy->resize((size_t(sb.st_size) + 7) / 8);
        } catch (const std::bad_alloc&) {
            ::close(fd);
            return Status(ErrorCode::kOutOfMemory, "cannot allocate " + std::to_string(sb.st_size) + " bytes to read '" +
                                                       path + "'");
        }
        auto* dst = reinterpret_cast<uint8_t*>(copy->data());
        uint64_t done = 0;
        while (done < uint64_t(sb.st_size)) {
            const ssize_t n = ::pread(fd, dst + done, size_t(std::min<uint64_t>(uint64_t(sb.st_size) - done, 1 << 30)),
                                      off_t(done));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;  // the file shrank while read: parse what there is (File_Size tells)
            done += uint64_t(n);
        }
        ::close(fd);
        return FileBytes{std::span<const uint8_t>(dst, size_t(done)), copy};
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
    return FileBytes{std::span<const uint8_t>(static_cast<const uint8_t*>(map->addr), map->size), map};
}

Expected<QuadStack> readFile(const std::string& path, const ReadOptions& options, FileInfo* info) {
    QS_ASSIGN_OR_RETURN(io_detail::FileBytes f, io_detail::loadFile(path, options));
    auto q = parse(f.bytes, options, info, f.backing);
    if (!q) return q.status().withContext("'" + path + "': ");
    return q;
}

}  // namespace qs
