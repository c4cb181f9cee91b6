#include "reference/safe_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "scene/error.h"

namespace shadecheck::reference {

namespace {

const char* kind_of(mode_t mode) {
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    if (S_ISLNK(mode)) return "a symbolic link";
    return "not a regular file";
}

/// An open descriptor of a regular file and its size, or Error.
struct Opened {
    int fd = -1;
    off_t size = 0;
    ~Opened() {
        if (fd >= 0) close(fd);
    }
};

void open_regular(const std::filesystem::path& file, const std::string& what, Opened& o) {
    struct stat before {};
    if (lstat(file.c_str(), &before) != 0)
        throw Error(fmt::format("{}: cannot read {}: {}", file.string(), what,
                                errno == ENOENT ? "no such file" : std::strerror(errno)));
    if (!S_ISREG(before.st_mode))
        throw Error(fmt::format("{}: expected {} as a regular file, found {}", file.string(), what,
                                kind_of(before.st_mode)));
    o.fd = open(file.c_str(), O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_NOCTTY | O_CLOEXEC);
    if (o.fd < 0)
        throw Error(
            fmt::format("{}: cannot open {}: {}", file.string(), what, std::strerror(errno)));
    struct stat after {};
    if (fstat(o.fd, &after) != 0 || !S_ISREG(after.st_mode) || after.st_ino != before.st_ino ||
        after.st_dev != before.st_dev)
        throw Error(
            fmt::format("{}: expected {} as a regular file, found it replaced while "
                        "opening it",
                        file.string(), what));
    o.size = after.st_size;
}

std::string read_at_most(const Opened& o, off_t from, std::size_t limit,
                         const std::filesystem::path& file, const std::string& what) {
    std::string bytes(limit, '\0');
    std::size_t got = 0;
    while (got < limit) {
        const ssize_t n = pread(o.fd, bytes.data() + got, limit - got, from + off_t(got));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0)
            throw Error(
                fmt::format("{}: cannot read {}: {}", file.string(), what, std::strerror(errno)));
        if (n == 0) break;
        got += std::size_t(n);
    }
    bytes.resize(got);
    return bytes;
}

}  // namespace

std::string read_regular_file(const std::filesystem::path& file, std::size_t max_bytes,
                              const std::string& what) {
    Opened o;
    open_regular(file, what, o);
    if (std::uintmax_t(o.size) > max_bytes)
        throw Error(fmt::format("{}: expected {} of at most {} bytes, found {} bytes",
                                file.string(), what, max_bytes, std::uintmax_t(o.size)));
    // One byte more than its size tells a file that grows while it is read.
    std::string bytes = read_at_most(o, 0, std::size_t(o.size) + 1, file, what);
    if (bytes.size() > std::size_t(o.size))
        throw Error(
            fmt::format("{}: expected {} that stays as it is, found it growing while "
                        "it was read",
                        file.string(), what));
    return bytes;
}

std::string read_regular_tail(const std::filesystem::path& file, std::size_t max_bytes,
                              const std::string& what) {
    Opened o;
    open_regular(file, what, o);
    const off_t from = o.size > off_t(max_bytes) ? o.size - off_t(max_bytes) : 0;
    return read_at_most(o, from, std::size_t(o.size - from), file, what);
}

}  // namespace shadecheck::reference
