#include "util/read_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "util/error.h"

namespace shadecheck {

namespace {

std::string type_of(mode_t mode) {
    namespace fs = std::filesystem;
    if (S_ISDIR(mode)) return describe_file_type(fs::file_type::directory);
    if (S_ISFIFO(mode)) return describe_file_type(fs::file_type::fifo);
    if (S_ISCHR(mode)) return describe_file_type(fs::file_type::character);
    if (S_ISBLK(mode)) return describe_file_type(fs::file_type::block);
    if (S_ISSOCK(mode)) return describe_file_type(fs::file_type::socket);
    if (S_ISLNK(mode)) return describe_file_type(fs::file_type::symlink);
    return describe_file_type(fs::file_type::unknown);
}

/// An open descriptor that closes itself.
struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

std::string limit_hint(std::string_view limit_name) {
    return limit_name.empty() ? std::string() : fmt::format(" ({})", limit_name);
}

/// Opens `path` for reading without blocking (O_NONBLOCK: a FIFO with no
/// writer would block a plain open) and checks what it is after the open, so
/// that nothing can swap the file between the check and the read. With
/// Links::refuse, a link is refused before the open (lstat) and in it
/// (O_NOFOLLOW), and the file opened must be the one lstat saw.
Fd open_regular(const std::filesystem::path& path, std::string_view what, Links links,
                std::uintmax_t& size) {
    const auto fail = [&](const std::string& why) {
        return Error(ErrorKind::io,
                     fmt::format("{}: cannot read the {}: {}", path.string(), what, why));
    };
    const auto not_regular = [&](mode_t mode) {
        return fail(fmt::format("it is {}, not a regular file", type_of(mode)));
    };
    struct stat before {};
    if (links == Links::refuse) {
        if (::lstat(path.c_str(), &before) != 0)
            throw fail(errno == ENOENT ? "no such file" : std::strerror(errno));
        if (!S_ISREG(before.st_mode)) throw not_regular(before.st_mode);
    }
    const int flags =
        O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | (links == Links::refuse ? O_NOFOLLOW : 0);
    Fd f{::open(path.c_str(), flags)};
    if (f.fd < 0) {
        const int e = errno;
        throw fail(e == ENOENT  ? "no such file"
                   : e == ELOOP ? "it is a symbolic link, not a regular file"
                                : std::strerror(e));
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) throw fail(std::strerror(errno));
    if (!S_ISREG(st.st_mode)) throw not_regular(st.st_mode);
    if (links == Links::refuse && (st.st_ino != before.st_ino || st.st_dev != before.st_dev))
        throw fail("it was replaced while it was being opened");
    size = std::uintmax_t(st.st_size);
    return f;
}

void check_size(const std::filesystem::path& path, std::string_view what, std::uintmax_t size,
                std::uintmax_t max_bytes, std::string_view limit_name) {
    if (size > max_bytes)
        throw Error(ErrorKind::limit,
                    fmt::format("{}: cannot read the {}: it holds {} bytes, more than the limit of "
                                "{} bytes{}",
                                path.string(), what, size, max_bytes, limit_hint(limit_name)));
}

/// Up to `limit` bytes from offset `from`.
std::string read_at_most(int fd, std::uintmax_t from, std::size_t limit,
                         const std::filesystem::path& path, std::string_view what) {
    std::string bytes(limit, '\0');
    std::size_t got = 0;
    while (got < limit) {
        const ssize_t n = ::pread(fd, bytes.data() + got, limit - got, off_t(from + got));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0)
            throw Error(ErrorKind::io, fmt::format("{}: cannot read the {}: {}", path.string(),
                                                   what, std::strerror(errno)));
        if (n == 0) break;
        got += std::size_t(n);
    }
    bytes.resize(got);
    return bytes;
}

}  // namespace

std::string describe_file_type(std::filesystem::file_type type) {
    namespace fs = std::filesystem;
    switch (type) {
        case fs::file_type::regular:
            return "a regular file";
        case fs::file_type::directory:
            return "a folder";
        case fs::file_type::symlink:
            return "a symbolic link";
        case fs::file_type::block:
            return "a block device";
        case fs::file_type::character:
            return "a character device";
        case fs::file_type::fifo:
            return "a FIFO";
        case fs::file_type::socket:
            return "a socket";
        case fs::file_type::not_found:
            return "missing";
        default:
            return "not a regular file";
    }
}

std::uintmax_t check_regular_file(const std::filesystem::path& path, std::string_view what,
                                  std::uintmax_t max_bytes, std::string_view limit_name,
                                  Links links) {
    std::uintmax_t size = 0;
    open_regular(path, what, links, size);
    check_size(path, what, size, max_bytes, limit_name);
    return size;
}

std::string read_regular_file(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, std::string_view limit_name, Links links) {
    std::uintmax_t size = 0;
    const Fd f = open_regular(path, what, links, size);
    check_size(path, what, size, max_bytes, limit_name);
    // One byte more than fstat said: a file that grows while it is read is
    // seen (and refused: someone is still writing it), never read without end.
    std::string bytes = read_at_most(f.fd, 0, std::size_t(size) + 1, path, what);
    if (bytes.size() > size)
        throw Error(ErrorKind::io,
                    fmt::format("{}: cannot read the {}: it grew while it was being read",
                                path.string(), what));
    return bytes;
}

std::string read_regular_tail(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, Links links) {
    std::uintmax_t size = 0;
    const Fd f = open_regular(path, what, links, size);
    const std::uintmax_t from = size > max_bytes ? size - max_bytes : 0;
    return read_at_most(f.fd, from, std::size_t(size - from), path, what);
}

}  // namespace shadecheck
