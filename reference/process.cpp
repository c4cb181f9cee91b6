#include "reference/process.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "reference/fork_safe.h"
#include "reference/interrupt.h"
#include "scene/error.h"
#include "util/escape.h"
#include "util/read_file.h"

namespace shadecheck::reference {

namespace {

using Clock = std::chrono::steady_clock;

/// What the watchdog tells shadecheck about the renderer when its tree is gone.
struct WatchReport {
    int status = 0;      ///< waitpid status of the renderer
    int timed_out = 0;   ///< 1 when the timeout ended it
    int exec_errno = 0;  ///< non-zero when execve failed
    int killed = 0;      ///< 1 when shadecheck asked for (or died before) the end
};

std::vector<char*> c_strings(const std::vector<std::string>& v) {
    std::vector<char*> out;
    for (const std::string& s : v) out.push_back(const_cast<char*>(s.c_str()));
    out.push_back(nullptr);
    return out;
}

/// In the renderer, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_child(const ProcessSpec& spec, char* const* argv, char* const* envp,
                             int out_fd, int err_fd, int report_fd, pid_t watchdog) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // should the watchdog itself be killed
    if (getppid() != watchdog) _exit(127);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_DFL);
    if (dup2(out_fd, 1) < 0 || dup2(err_fd, 2) < 0 || chdir(spec.cwd.c_str()) != 0) {
        const int e = errno;
        (void)!write(report_fd, &e, sizeof e);
        _exit(127);
    }
    const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull >= 0) dup2(devnull, 0);
    rlimit core{0, 0};
    setrlimit(RLIMIT_CORE, &core);
    if (spec.memory_limit_bytes > 0) {
        rlimit as{spec.memory_limit_bytes, spec.memory_limit_bytes};
        setrlimit(RLIMIT_AS, &as);
    }
    execve(argv[0], argv, envp);
    const int e = errno;
    (void)!write(report_fd, &e, sizeof e);
    _exit(127);
}

/// Ends the renderer `leader` and every descendant: its group first, then,
/// round by round, every child this subreaper has (orphans are re-parented
/// here, whatever session they made), until none is left. Returns the
/// leader's status.
int kill_tree(pid_t leader, bool leader_reaped, int leader_status) {
    if (!leader_reaped) kill(-leader, SIGKILL);  // its group id cannot be reused before reaping
    int status = leader_status;
    for (;;) {
        fork_safe::signal_children(SIGKILL);
        int st = 0;
        const pid_t r = waitpid(-1, &st, 0);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) break;  // ECHILD: nothing left
        if (r == leader) status = st;
    }
    return status;
}

/// Waits for `pid` to exit without reaping it, until `deadline` or until
/// `ctl` is readable or closed. Returns 1 on exit, 2 on ctl, 0 on deadline.
int wait_event(pid_t pid, int pidfd, int ctl, Clock::time_point deadline) {
    for (;;) {
        siginfo_t info{};
        const int r = waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT);
        if ((r == 0 && info.si_pid == pid) || (r < 0 && errno == ECHILD)) return 1;
        const auto now = Clock::now();
        if (now >= deadline) return 0;
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
        // Without a pidfd, wake every 20 ms to look at the renderer.
        const int wait_ms = int(std::min<long long>(left.count() + 1, pidfd >= 0 ? 60'000 : 20));
        pollfd fds[2] = {{ctl, POLLIN, 0}, {pidfd, POLLIN, 0}};
        const int n = poll(fds, pidfd >= 0 ? 2 : 1, wait_ms);
        if (n > 0 && fds[0].revents) return 2;
    }
}

/// Moves `fds` to 3, 4, ... and closes every other descriptor, so that this
/// process holds no other watchdog's pipe (which would keep it from seeing EOF).
void keep_only(int* fds, int count) {
    for (int k = 0; k < count; ++k) fds[k] = fcntl(fds[k], F_DUPFD, 16 + count);
    for (int k = 0; k < count; ++k) {
        dup2(fds[k], 3 + k);
        fcntl(3 + k, F_SETFD, FD_CLOEXEC);  // the renderer inherits none of them
        fds[k] = 3 + k;
    }
    close_range(unsigned(3 + count), ~0U, 0);
}

/// The watchdog: a child subreaper between shadecheck and the renderer. It
/// starts the renderer, enforces the timeout, and ends the whole tree when
/// the renderer exits, when shadecheck writes to `ctl`, or when shadecheck
/// dies (EOF on `ctl`). Only system calls; never returns.
[[noreturn]] void watchdog(const ProcessSpec& spec, char* const* argv, char* const* envp,
                           int out_fd, int err_fd, int ctl_fd, int status_fd) {
    setpgid(0, 0);  // a kill of shadecheck's process group does not reach it
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_IGN);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    int fds[4] = {out_fd, err_fd, ctl_fd, status_fd};
    keep_only(fds, 4);
    const int out = fds[0], err = fds[1], ctl = fds[2], status_out = fds[3];
    WatchReport rep;
    int report[2];
    if (pipe2(report, O_CLOEXEC) != 0) {
        rep.exec_errno = errno;
        (void)!write(status_out, &rep, sizeof rep);
        _exit(0);
    }
    const pid_t self = getpid();
    const pid_t pid = fork();
    if (pid == 0) exec_child(spec, argv, envp, out, err, report[1], self);
    close(out);
    close(err);
    close(report[1]);
    if (pid < 0) {
        rep.exec_errno = errno;
        (void)!write(status_out, &rep, sizeof rep);
        _exit(0);
    }
    setpgid(pid, pid);  // also here, so the group exists before we might signal it
    if (read(report[0], &rep.exec_errno, sizeof rep.exec_errno) != sizeof rep.exec_errno)
        rep.exec_errno = 0;
    close(report[0]);
    const int pidfd = int(syscall(SYS_pidfd_open, pid, 0));
    // A timeout beyond ten years is no timeout (and cannot overflow the clock).
    const double seconds = spec.timeout_seconds > 0 ? std::min(spec.timeout_seconds, 3.2e8) : 0.0;
    const auto deadline_after = [seconds] {
        return Clock::now() +
               std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    };
    auto deadline = deadline_after();
    int event;
    // shadecheck writes 'E' when the batch made progress (the timeout starts
    // again), anything else or EOF to end the tree.
    while ((event = wait_event(pid, pidfd, ctl, deadline)) == 2) {
        char byte = 0;
        const ssize_t n = read(ctl, &byte, 1);
        if (n < 0 && errno == EINTR) continue;
        if (n != 1 || byte != 'E') break;
        deadline = deadline_after();
    }
    if (event == 0) {
        rep.timed_out = 1;
        kill(-pid, SIGTERM);
        fork_safe::signal_children(SIGTERM);
        event = wait_event(pid, pidfd, ctl, Clock::now() + std::chrono::seconds(1));
    }
    if (event == 2) rep.killed = 1;
    rep.status = kill_tree(pid, false, 0);
    (void)!write(status_out, &rep, sizeof rep);
    _exit(0);
}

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

/// Writes one byte to the watchdog's control pipe. The watchdog may have
/// ended (its tree gone, its report on the way) since the last poll: then
/// the write fails with EPIPE, and the SIGPIPE it raises for this thread is
/// blocked and taken here, not left to end shadecheck.
void tell_watchdog(int ctl, char byte) {
    sigset_t pipe_only, before;
    sigemptyset(&pipe_only);
    sigaddset(&pipe_only, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_only, &before);
    const bool pending_before = [&] {
        sigset_t pending;
        return sigpending(&pending) == 0 && sigismember(&pending, SIGPIPE);
    }();
    if (write(ctl, &byte, 1) < 0 && errno == EPIPE && !pending_before) {
        const timespec now{0, 0};
        while (sigtimedwait(&pipe_only, nullptr, &now) < 0 && errno == EINTR) {
        }
    }
    pthread_sigmask(SIG_SETMASK, &before, nullptr);
}

/// shadecheck's side: waits for the watchdog's report, or for a signal
/// (reference/interrupt.h), in which case it asks the watchdog to end the
/// tree now and waits for that.
Waited wait_for_watchdog(pid_t watchdog, int ctl, int status_in, WatchReport& rep, bool& reported,
                         const std::function<bool()>& progressed) {
    Waited how = Waited::done;
    for (;;) {
        pollfd fds[2] = {{status_in, POLLIN, 0}, {interrupt_fd(), POLLIN, 0}};
        const int n = poll(fds, fds[1].fd >= 0 ? 2 : 1, progressed ? 100 : -1);
        if (n < 0 && errno == EINTR) continue;
        if (n == 0) {
            if (how == Waited::done && progressed()) tell_watchdog(ctl, 'E');
            continue;
        }
        if (n > 0 && fds[1].revents && how == Waited::done) {
            how = Waited::interrupted;
            tell_watchdog(ctl, 'K');
            continue;  // the report comes once the tree is gone
        }
        if (n > 0 && fds[0].revents) break;
    }
    reported = read_full(status_in, &rep, sizeof rep) == sizeof rep;
    int st = 0;
    while (waitpid(watchdog, &st, 0) < 0 && errno == EINTR) {
    }
    return how;
}

}  // namespace

ProcessResult run_process(const ProcessSpec& spec) {
    if (spec.argv.empty()) throw Error("run_process: expected a program to run, got none");
    WatchReport rep;
    bool reported = false;
    Waited how = Waited::done;
    const auto start = Clock::now();
    {
        const ActiveRun active;
        if (interrupted_signal()) how = Waited::interrupted;
        if (how == Waited::done) {
            const std::vector<char*> argv = c_strings(spec.argv), envp = c_strings(spec.env);
            const int out_fd = open_output(spec.stdout_file),
                      err_fd = open_output(spec.stderr_file);
            int ctl[2], status[2];
            if (pipe2(ctl, O_CLOEXEC) != 0 || pipe2(status, O_CLOEXEC) != 0) {
                close(out_fd);
                close(err_fd);
                throw Error(fmt::format("pipe: {}", std::strerror(errno)));
            }
            const pid_t watcher = fork();
            if (watcher == 0)
                watchdog(spec, argv.data(), envp.data(), out_fd, err_fd, ctl[0], status[1]);
            const int fork_errno = errno;
            close(out_fd);
            close(err_fd);
            close(ctl[0]);
            close(status[1]);
            if (watcher < 0) {
                close(ctl[1]);
                close(status[0]);
                throw Error(fmt::format("{}: cannot start: fork failed: {}", spec.argv[0],
                                        std::strerror(fork_errno)));
            }
            how = wait_for_watchdog(watcher, ctl[1], status[0], rep, reported, spec.progressed);
            close(ctl[1]);
            close(status[0]);
        }
    }
    if (how == Waited::interrupted) finish_interrupt();
    ProcessResult r;
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (!reported)
        throw Error(fmt::format("{}: the watchdog process ended without a report", spec.argv[0]));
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
