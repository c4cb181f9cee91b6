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
    return describe_file_type(fs::file_type::unknown);
}

/// An open descriptor that closes itself.
struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

/// Opens `path` for reading without blocking (O_NONBLOCK: a FIFO with no
/// writer would block a plain open) and checks what it is after the open, so
/// that nothing can swap the file between the check and the read.
Fd open_regular(const std::filesystem::path& path, std::string_view what, std::uintmax_t max_bytes,
                std::string_view limit_name, std::uintmax_t& size) {
    const auto fail = [&](ErrorKind kind, const std::string& why) {
        return Error(kind, fmt::format("{}: cannot read the {}: {}", path.string(), what, why));
    };
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
    if (f.fd < 0) {
        const int e = errno;
        throw fail(ErrorKind::io, e == ENOENT ? "no such file" : std::strerror(e));
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) throw fail(ErrorKind::io, std::strerror(errno));
    if (!S_ISREG(st.st_mode))
        throw fail(ErrorKind::io, fmt::format("it is {}, not a regular file", type_of(st.st_mode)));
    size = std::uintmax_t(st.st_size);
    if (size > max_bytes)
        throw fail(
            ErrorKind::limit,
            fmt::format("it holds {} bytes, more than the limit of {} bytes{}", size, max_bytes,
                        limit_name.empty() ? std::string() : fmt::format(" ({})", limit_name)));
    return f;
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
                                  std::uintmax_t max_bytes, std::string_view limit_name) {
    std::uintmax_t size = 0;
    open_regular(path, what, max_bytes, limit_name, size);
    return size;
}

std::string read_regular_file(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, std::string_view limit_name) {
    std::uintmax_t size = 0;
    const Fd f = open_regular(path, what, max_bytes, limit_name, size);
    // Room for one byte more than fstat said, so that the end of the file is
    // seen without growing the buffer; a file that grows while it is read is
    // still bounded by max_bytes + 1.
    const std::uintmax_t cap = max_bytes < UINTMAX_MAX ? max_bytes + 1 : max_bytes;
    std::string bytes;
    bytes.resize(std::size_t(std::min<std::uintmax_t>(size + 1, cap)));
    std::size_t got = 0;
    for (;;) {
        if (got == bytes.size()) {
            if (bytes.size() > max_bytes) break;
            bytes.resize(std::size_t(std::min<std::uintmax_t>(cap, bytes.size() + 65536)));
        }
        const ssize_t n = ::read(f.fd, bytes.data() + got, bytes.size() - got);
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Error(ErrorKind::io, fmt::format("{}: cannot read the {}: {}", path.string(),
                                                   what, std::strerror(errno)));
        }
        if (n == 0) break;
        got += std::size_t(n);
    }
    if (got > max_bytes)
        throw Error(
            ErrorKind::limit,
            fmt::format("{}: cannot read the {}: it grew past the limit of {} bytes{}",
                        path.string(), what, max_bytes,
                        limit_name.empty() ? std::string() : fmt::format(" ({})", limit_name)));
    bytes.resize(got);
    return bytes;
}

}  // namespace shadecheck
