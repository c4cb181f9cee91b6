#include "reference/scratch_folder.h"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "reference/interrupt.h"
#include "reference/process.h"
#include "reference/watchdog_protocol.h"
#include "scene/error.h"

namespace shadecheck::reference {

namespace fs = std::filesystem;

namespace {

/// POV-Ray splits command-line options at spaces and reads ';' as a comment.
bool option_safe(const std::string& path) {
    for (char c : path)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '/' || c == '_' || c == '.' || c == '-'))
            return false;
    return true;
}

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream f(p, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw Error(fmt::format("{}: cannot write the scratch folder's file", p.string()));
}

/// The folder's watchdog: `shadecheck-watchdog folder ROOT`
/// (reference/watchdog_main.cpp), started with posix_spawn, holding the read
/// end of a pipe whose write end only shadecheck holds; it removes the
/// folder when it reads EOF: when the ScratchFolder is destroyed (the folder
/// is gone already) or when shadecheck dies in any way, kill -9 included.
/// Returns the write end and the child's pid, or −1 when it cannot start
/// (the folder is then only removed by the destructor or an interrupt).
int start_folder_watchdog(const fs::path& program, const fs::path& folder, pid_t& pid) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return -1;
    int read_end = fds[0];
    if (read_end < watchdog::kProcessFds) {
        read_end = fcntl(fds[0], F_DUPFD_CLOEXEC, watchdog::kProcessFds);
        close(fds[0]);
    }
    pid = read_end < 0 ? -1 : spawn_watchdog(program, {"folder", folder.string()}, {read_end});
    if (read_end >= 0) close(read_end);
    if (pid < 0) {
        close(fds[1]);
        return -1;
    }
    return fds[1];
}

}  // namespace

ScratchFolder::ScratchFolder(const std::string& tag, const fs::path& parent, bool keep)
    : m_keep(keep) {
    const fs::path watchdog_exe = keep ? fs::path() : locate_watchdog();
    std::error_code ec;
    const fs::path base = parent.empty() ? fs::temp_directory_path(ec) : fs::absolute(parent, ec);
    if (ec)
        throw Error(fmt::format("{} scratch folder: no temporary folder: {}", tag, ec.message()));
    std::string tmpl = (base / ("shadecheck-" + tag + "-XXXXXX")).string();
    if (!mkdtemp(tmpl.data()))
        throw Error(fmt::format("{}: cannot create the {} scratch folder: {}", tmpl, tag,
                                std::strerror(errno)));
    m_root = tmpl;
    if (!option_safe(m_root.string())) {
        fs::remove_all(m_root, ec);
        throw Error(
            fmt::format("{}: expected a scratch folder path of [A-Za-z0-9/_.-] only "
                        "(POV-Ray splits options at spaces); set TMPDIR to such a folder",
                        m_root.string()));
    }
    if (interrupted_signal()) {
        fs::remove_all(m_root, ec);
        finish_interrupt();
    }
    if (!m_keep) {
        register_scratch(m_root);
        m_watchdog_fd = start_folder_watchdog(watchdog_exe, m_root, m_watchdog_pid);
    }
    try {
        for (const fs::path& d : {in(), out(), work(), home() / ".povray" / "3.7"})
            fs::create_directories(d);
        write_file(home() / ".povray" / "3.7" / "povray.conf", povray_conf());
        write_file(m_root / "povray.ini", "; shadecheck: every option is on the command line\n");
    } catch (...) {
        release();
        throw;
    }
}

ScratchFolder::~ScratchFolder() {
    release();
}

void ScratchFolder::release() {
    if (m_keep) return;
    std::error_code ec;
    fs::remove_all(m_root, ec);
    unregister_scratch(m_root);
    if (m_watchdog_fd >= 0) {
        close(m_watchdog_fd);  // EOF: the watchdog looks once more and exits
        int status = 0;
        while (waitpid(m_watchdog_pid, &status, 0) < 0 && errno == EINTR) {
        }
        m_watchdog_fd = -1;
    }
}

std::string ScratchFolder::povray_conf() const {
    // A user conf can only tighten the system one; its [Permitted Paths]
    // replaces the system list (unixoptions.cpp).
    return fmt::format(
        "; shadecheck: one untrusted render, strict I/O\n"
        "[File I/O Security]\nrestricted\n"
        "[Shellout Security]\nforbidden\n"
        "[Permitted Paths]\nread = {}\nread+write = {}\n",
        in().string(), out().string());
}

std::vector<std::string> ScratchFolder::environment() const {
    return {"PATH=/usr/local/bin:/usr/bin:/bin", "HOME=" + home().string(),
            "POVINI=" + (m_root / "povray.ini").string(), "LC_ALL=C"};
}

}  // namespace shadecheck::reference
