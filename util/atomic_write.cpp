#include "util/atomic_write.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>

#include "util/error.h"
#include "util/read_file.h"

namespace shadecheck {

namespace fs = std::filesystem;

fs::path temporary_beside(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    return folder / ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + target.extension().string());
}

void check_replaceable(const fs::path& target) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(target, ec);
    if (ec || st.type() == fs::file_type::not_found || st.type() == fs::file_type::regular) return;
    throw Error(ErrorKind::io, target.string() + ": cannot write: it is " +
                                   describe_file_type(st.type()) +
                                   ", and an output replaces only a regular file");
}

void write_atomically(const fs::path& target,
                      const std::function<void(const fs::path& tmp)>& write) {
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw Error(ErrorKind::io, target.string() + ": cannot write: folder '" + folder.string() +
                                       "' does not exist");
    check_replaceable(target);
    const fs::path tmp = temporary_beside(target);
    try {
        write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(ErrorKind::io, target.string() + ": cannot write: " + ec.message());
    }
}

void write_text_atomically(const fs::path& target, std::string_view bytes) {
    write_atomically(target, [&](const fs::path& tmp) {
        const auto fail = [&] {
            return Error(ErrorKind::io,
                         target.string() + ": cannot write: " + std::strerror(errno));
        };
        const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd < 0) throw fail();
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                if (n == 0) errno = EIO;
                const Error e = fail();
                ::close(fd);
                throw e;
            }
            done += std::size_t(n);
        }
        if (::fsync(fd) != 0 || ::close(fd) != 0) throw fail();
    });
}

void create_output_folder(const fs::path& dir, std::string_view what) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec)
        throw Error(ErrorKind::io, dir.string() + ": cannot create the " + std::string(what) +
                                       " folder: " + ec.message());
}

}  // namespace shadecheck
