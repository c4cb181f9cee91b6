#include "reference/process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "reference/interrupt.h"
#include "reference/watchdog_protocol.h"
#include "scene/error.h"
#include "util/escape.h"
#include "util/read_file.h"

namespace shadecheck::reference {

namespace {

using Clock = std::chrono::steady_clock;
using watchdog::WatchReport;
namespace fs = std::filesystem;

bool executable_file(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0;
}

/// The spec for the watchdog (reference/watchdog_protocol.h).
std::string encode_spec(const ProcessSpec& spec) {
    watchdog::SpecHeader h;
    h.timeout_seconds = spec.timeout_seconds;
    h.memory_limit_bytes = spec.memory_limit_bytes;
    h.argc = std::uint32_t(spec.argv.size());
    h.envc = std::uint32_t(spec.env.size());
    std::string out(reinterpret_cast<const char*>(&h), sizeof h);
    const auto add = [&](const std::string& text, const char* what, std::size_t k) {
        if (text.find('\0') != std::string::npos)
            throw Error(fmt::format("{}: {} {} holds a NUL byte, which no program can receive",
                                    spec.argv[0], what, k));
        const auto n = std::uint32_t(text.size());
        out.append(reinterpret_cast<const char*>(&n), sizeof n);
        out += text;
    };
    add(spec.cwd.string(), "the working folder", 0);
    for (std::size_t k = 0; k < spec.argv.size(); ++k) add(spec.argv[k], "argument", k);
    for (std::size_t k = 0; k < spec.env.size(); ++k) add(spec.env[k], "environment entry", k);
    return out;
}

/// A descriptor that owns `fd`. RAII.
struct Fd {
    int fd = -1;
    Fd() = default;
    explicit Fd(int f) : fd(f) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() { reset(); }
    void reset(int f = -1) {
        if (fd >= 0) close(fd);
        fd = f;
    }
};

/// Moves `fd` to a number of at least `low` (close-on-exec), so that the
/// spawned watchdog's dup2 onto 3, 4, ... cannot overwrite another source.
void raise_fd(Fd& fd, int low) {
    if (fd.fd >= low) return;
    const int moved = fcntl(fd.fd, F_DUPFD_CLOEXEC, low);
    if (moved < 0) throw Error(fmt::format("fcntl(F_DUPFD_CLOEXEC): {}", std::strerror(errno)));
    fd.reset(moved);
}

}  // namespace

fs::path locate_watchdog(const fs::path& self_exe, const fs::path& built) {
    if (!self_exe.empty() && executable_file(self_exe.parent_path() / watchdog::kName))
        return self_exe.parent_path() / watchdog::kName;
    if (!built.empty() && executable_file(built)) return built;
    throw Error(ErrorKind::renderer,
                fmt::format("{}: not found beside {} nor at '{}' (build the target {}: `cmake "
                            "--build build --target {}`, or install it beside shadecheck)",
                            watchdog::kName, self_exe.string(), built.string(), watchdog::kName,
                            watchdog::kName));
}

fs::path locate_watchdog() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    return locate_watchdog(ec ? fs::path() : self, SHADECHECK_WATCHDOG);
}

pid_t spawn_watchdog(const fs::path& program, const std::vector<std::string>& args,
                     const std::vector<int>& fds) {
    posix_spawn_file_actions_t actions;
    posix_spawnattr_t attr;
    if (int e = posix_spawn_file_actions_init(&actions); e != 0) return -e;
    if (int e = posix_spawnattr_init(&attr); e != 0) {
        posix_spawn_file_actions_destroy(&actions);
        return -e;
    }
    int e = 0;
    const int first_free = 3 + int(fds.size());
    // fds[k] becomes 3 + k; 0, 1 and 2 are /dev/null; nothing else is open.
    for (std::size_t k = 0; k < fds.size() && e == 0; ++k)
        e = fds[k] < first_free ? EINVAL
                                : posix_spawn_file_actions_adddup2(&actions, fds[k], 3 + int(k));
    if (e == 0) e = posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDWR, 0);
    if (e == 0) e = posix_spawn_file_actions_adddup2(&actions, 0, 1);
    if (e == 0) e = posix_spawn_file_actions_adddup2(&actions, 0, 2);
    if (e == 0) e = posix_spawn_file_actions_addclosefrom_np(&actions, first_free);
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    if (e == 0)
        e = posix_spawnattr_setflags(
            &attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    if (e == 0) e = posix_spawnattr_setpgroup(&attr, 0);
    if (e == 0) e = posix_spawnattr_setsigmask(&attr, &none);
    if (e == 0) e = posix_spawnattr_setsigdefault(&attr, &all);
    std::vector<std::string> words = {program.string()};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    char* no_env[] = {nullptr};
    pid_t pid = -1;
    if (e == 0) e = posix_spawn(&pid, program.c_str(), &actions, &attr, argv.data(), no_env);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    return e == 0 ? pid : -e;
}

namespace {

/// Reads exactly `size` bytes unless EOF comes first; returns the count.
std::size_t read_full(int fd, void* buf, std::size_t size) {
    std::size_t got = 0;
    while (got < size) {
        const ssize_t n = read(fd, static_cast<char*>(buf) + got, size - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += std::size_t(n);
    }
    return got;
}

int open_output(const std::filesystem::path& p) {
    const int fd = open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (fd < 0)
        throw Error(fmt::format("{}: cannot create the capture file: {}", p.string(),
                                std::strerror(errno)));
    return fd;
}

/// What a capture file ends with: at most its last 1 MiB (a renderer may
/// write without end; the messages and statistics come last).
std::string capture_tail(const std::filesystem::path& p) {
    try {
        return read_regular_tail(p, "renderer's captured output", 1u << 20, Links::refuse);
    } catch (const Error& e) {
        return std::string("[") + e.what() + "]";
    }
}

enum class Waited { done, interrupted };

/// Sends `byte` to the watchdog; a watchdog already gone is no error.
void tell(int ctl, char byte) {
    while (send(ctl, &byte, 1, MSG_NOSIGNAL) < 0 && errno == EINTR) {
    }
}

/// shadecheck's side: waits for the watchdog's report, or for a signal
/// (reference/interrupt.h), in which case it asks the watchdog to end the
/// tree now and waits for that.
Waited wait_for_watchdog(pid_t watcher, int ctl, int status_in, WatchReport& rep, bool& reported,
                         const std::function<bool()>& progressed) {
    Waited how = Waited::done;
    for (;;) {
        pollfd fds[2] = {{status_in, POLLIN, 0}, {interrupt_fd(), POLLIN, 0}};
        const int n = poll(fds, fds[1].fd >= 0 ? 2 : 1, progressed ? 100 : -1);
        if (n < 0 && errno == EINTR) continue;
        if (n == 0) {
            if (how == Waited::done && progressed()) tell(ctl, 'E');
            continue;
        }
        if (n > 0 && fds[1].revents && how == Waited::done) {
            how = Waited::interrupted;
            tell(ctl, 'K');
            continue;  // the report comes once the tree is gone
        }
        if (n > 0 && fds[0].revents) break;
    }
    reported = read_full(status_in, &rep, sizeof rep) == sizeof rep;
    int st = 0;
    while (waitpid(watcher, &st, 0) < 0 && errno == EINTR) {
    }
    return how;
}

}  // namespace

ProcessResult run_process(const ProcessSpec& spec) {
    if (spec.argv.empty()) throw Error("run_process: expected a program to run, got none");
    const std::string encoded = encode_spec(spec);
    const fs::path watchdog_exe = locate_watchdog();
    WatchReport rep;
    bool reported = false;
    Waited how = Waited::done;
    const auto start = Clock::now();
    {
        const ActiveRun active;
        if (interrupted_signal()) how = Waited::interrupted;
        if (how == Waited::done) {
            Fd spec_fd(memfd_create("shadecheck-watchdog-spec", MFD_CLOEXEC));
            if (spec_fd.fd < 0) throw Error(fmt::format("memfd_create: {}", std::strerror(errno)));
            for (std::size_t done = 0; done < encoded.size();) {
                const ssize_t n = write(spec_fd.fd, encoded.data() + done, encoded.size() - done);
                if (n < 0 && errno == EINTR) continue;
                if (n <= 0)
                    throw Error(fmt::format("{}: cannot write the watchdog's spec: {}",
                                            spec.argv[0], std::strerror(errno)));
                done += std::size_t(n);
            }
            Fd out_fd(open_output(spec.stdout_file)), err_fd(open_output(spec.stderr_file));
            // ctl is a socket pair, not a pipe: a write after the watchdog has
            // exited (a batch's last progress as it ends) must fail with
            // EPIPE, not end shadecheck by SIGPIPE (MSG_NOSIGNAL).
            int ctl_pipe[2], status_pipe[2];
            if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ctl_pipe) != 0)
                throw Error(fmt::format("socketpair: {}", std::strerror(errno)));
            Fd ctl_in(ctl_pipe[0]), ctl(ctl_pipe[1]);
            if (pipe2(status_pipe, O_CLOEXEC) != 0)
                throw Error(fmt::format("pipe: {}", std::strerror(errno)));
            Fd status_in(status_pipe[0]), status_out(status_pipe[1]);
            for (Fd* fd : {&spec_fd, &out_fd, &err_fd, &ctl_in, &status_out})
                raise_fd(*fd, watchdog::kProcessFds);
            const pid_t watcher =
                spawn_watchdog(watchdog_exe, {"process"},
                               {spec_fd.fd, out_fd.fd, err_fd.fd, ctl_in.fd, status_out.fd});
            for (Fd* fd : {&spec_fd, &out_fd, &err_fd, &ctl_in, &status_out}) fd->reset();
            if (watcher < 0)
                throw Error(fmt::format("{}: cannot start: cannot start {}: {}", spec.argv[0],
                                        watchdog_exe.string(), std::strerror(-watcher)));
            how = wait_for_watchdog(watcher, ctl.fd, status_in.fd, rep, reported, spec.progressed);
        }
    }
    if (how == Waited::interrupted) finish_interrupt();
    ProcessResult r;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (!reported)
        throw Error(fmt::format("{}: the watchdog process ended without a report", spec.argv[0]));
    if (rep.bad_spec != 0)
        throw Error(ErrorKind::renderer,
                    fmt::format("{}: {} could not read the run it was given (one from another "
                                "build? build the target {} again)",
                                spec.argv[0], watchdog_exe.string(), watchdog::kName));
    if (rep.exec_errno != 0)
        throw Error(fmt::format("{}: cannot run: {}", spec.argv[0], std::strerror(rep.exec_errno)));
    r.timed_out = rep.timed_out != 0;
    if (WIFEXITED(rep.status)) r.exit_code = WEXITSTATUS(rep.status);
    if (WIFSIGNALED(rep.status)) r.signal = WTERMSIG(rep.status);
    r.out = capture_tail(spec.stdout_file);
    r.err = capture_tail(spec.stderr_file);
    return r;
}

std::string last_lines(const std::string& text, std::size_t n) {
    std::vector<std::string> lines;
    std::string line;
    const auto flush = [&] {
        const auto b = line.find_first_not_of(" \t"), e = line.find_last_not_of(" \t");
        if (b != std::string::npos) lines.push_back(line.substr(b, e - b + 1));
        line.clear();
    };
    for (char c : text) {
        if (c == '\n' || c == '\r')
            flush();
        else
            line += c;
    }
    flush();
    std::string out;
    for (std::size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i)
        out += (out.empty() ? "" : " | ") + escape_control_bytes(lines[i]);
    return out;
}
std::filesystem::path find_on_path(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        const std::size_t end = std::min(dirs.find(':', start), dirs.size());
        const std::filesystem::path candidate =
            std::filesystem::path(dirs.substr(start, end - start)) / program;
        if (end > start && access(candidate.c_str(), X_OK) == 0 &&
            std::filesystem::is_regular_file(candidate))
            return std::filesystem::absolute(candidate);
        start = end + 1;
    }
    return {};
}

}  // namespace shadecheck::reference
