// shadecheck-watchdog: the small process between shadecheck and a renderer,
// and the one that removes a scratch folder should shadecheck die. Its own
// executable, started with posix_spawn, so that shadecheck never forks a copy
// of its own (large, multi-threaded) address space: while such a copy lived,
// every page shadecheck wrote took a copy-on-write fault (docs/povray.md,
// "Processes, interruption, renderer output"). The protocol and the file
// descriptors are in reference/watchdog_protocol.h. libc and
// reference/fork_safe.cpp only.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#include "reference/fork_safe.h"
#include "reference/watchdog_protocol.h"

namespace {

using namespace shadecheck::reference;
using watchdog::WatchReport;

/// The run, as read from the spec descriptor.
struct Spec {
    watchdog::SpecHeader header;
    char* cwd = nullptr;
    char** argv = nullptr;
    char** envp = nullptr;
};

double now_seconds() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void ignore_stop_signals() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) signal(sig, SIG_IGN);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
}

/// Reads exactly `size` bytes at `offset`; false when the file ends first.
bool pread_full(int fd, void* buf, std::size_t size, off_t offset) {
    std::size_t got = 0;
    while (got < size) {
        const ssize_t n = pread(fd, static_cast<char*>(buf) + got, size - got, offset + off_t(got));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        got += std::size_t(n);
    }
    return true;
}

/// Parses the spec (reference/watchdog_protocol.h); false when it is not one.
bool read_spec(int fd, Spec& spec) {
    struct stat st {};
    constexpr off_t kMaxBytes = off_t(1) << 30;
    if (fstat(fd, &st) != 0 || st.st_size < off_t(sizeof spec.header) || st.st_size > kMaxBytes)
        return false;
    if (!pread_full(fd, &spec.header, sizeof spec.header, 0)) return false;
    const auto& h = spec.header;
    if (h.magic != watchdog::kMagic || h.version != watchdog::kVersion || h.argc < 1 ||
        h.argc > (1u << 20) || h.envc > (1u << 20))
        return false;
    const std::size_t body = std::size_t(st.st_size) - sizeof h;
    const std::size_t strings = 1 + std::size_t(h.argc) + std::size_t(h.envc);
    // Each string's bytes plus its NUL: never more than the body itself. The
    // pointers: cwd, NULL, argv..., NULL, envp..., NULL.
    char* text = static_cast<char*>(std::malloc(body + 1));
    char** ptrs = static_cast<char**>(std::malloc((strings + 3) * sizeof(char*)));
    if (!text || !ptrs || !pread_full(fd, text, body, off_t(sizeof h))) return false;
    std::size_t at = 0, out = 0;
    char** slot = ptrs;
    for (std::size_t k = 0; k < strings; ++k) {
        std::uint32_t n = 0;
        if (body - at < sizeof n) return false;
        std::memcpy(&n, text + at, sizeof n);
        at += sizeof n;
        if (body - at < n || std::memchr(text + at, 0, n)) return false;
        // Moving the bytes left over the length field leaves room for the NUL.
        std::memmove(text + out, text + at, n);
        text[out + n] = 0;
        *slot++ = text + out;
        if (k == 0 || k == h.argc) *slot++ = nullptr;  // after the cwd: none; after argv: its end
        out += n + 1;
        at += n;
    }
    if (at != body) return false;
    spec.cwd = ptrs[0];
    spec.argv = ptrs + 2;
    spec.envp = ptrs + 2 + h.argc + 1;
    *slot = nullptr;  // the environment's end
    return true;
}

/// In the renderer, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_child(const Spec& spec, int report_fd, pid_t watchdog) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // should the watchdog itself be killed
    if (getppid() != watchdog) _exit(127);
    // Every signal at its default action. Raw system calls, because glibc's
    // own sigaction refuses its internal signals (32 and 33), which its
    // posix_spawn leaves ignored in this watchdog (SIG_IGN survives exec).
    struct KernelSigaction {
        void (*handler)(int);
        unsigned long flags;
        void (*restorer)();
        unsigned long mask;
    } dfl{SIG_DFL, 0, nullptr, 0};
    for (int sig = 1; sig <= 64; ++sig)
        if (sig != SIGKILL && sig != SIGSTOP)
            syscall(SYS_rt_sigaction, sig, &dfl, nullptr, sizeof dfl.mask);
    if (dup2(watchdog::kOutFd, 1) < 0 || dup2(watchdog::kErrFd, 2) < 0 || chdir(spec.cwd) != 0) {
        const int e = errno;
        (void)!write(report_fd, &e, sizeof e);
        _exit(127);
    }
    const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull >= 0) dup2(devnull, 0);
    rlimit core{0, 0};
    setrlimit(RLIMIT_CORE, &core);
    if (spec.header.memory_limit_bytes > 0) {
        rlimit as{spec.header.memory_limit_bytes, spec.header.memory_limit_bytes};
        setrlimit(RLIMIT_AS, &as);
    }
    execve(spec.argv[0], spec.argv, spec.envp);
    const int e = errno;
    (void)!write(report_fd, &e, sizeof e);
    _exit(127);
}

/// Ends the renderer `leader` and every descendant: its group first, then,
/// round by round, every child this subreaper has (orphans are re-parented
/// here, whatever session they made), until none is left. Returns the
/// leader's status.
int kill_tree(pid_t leader) {
    kill(-leader, SIGKILL);  // its group id cannot be reused before reaping
    int status = 0;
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
int wait_event(pid_t pid, int pidfd, int ctl, double deadline) {
    for (;;) {
        siginfo_t info{};
        const int r = waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT);
        if ((r == 0 && info.si_pid == pid) || (r < 0 && errno == ECHILD)) return 1;
        const double left = deadline - now_seconds();
        if (left <= 0) return 0;
        // Without a pidfd, wake every 20 ms to look at the renderer.
        const double cap = pidfd >= 0 ? 60'000 : 20;
        const int wait_ms = int(left * 1000 + 1 < cap ? left * 1000 + 1 : cap);
        pollfd fds[2] = {{ctl, POLLIN, 0}, {pidfd, POLLIN, 0}};
        const int n = poll(fds, pidfd >= 0 ? 2 : 1, wait_ms);
        if (n > 0 && fds[0].revents) return 2;
    }
}

void send_report(const WatchReport& rep) {
    (void)!write(watchdog::kStatusFd, &rep, sizeof rep);
}

/// The renderer watchdog: a subreaper between shadecheck and the renderer.
/// It starts the renderer, enforces the timeout, and ends the whole tree
/// when the renderer exits, when shadecheck writes to ctl, or when
/// shadecheck dies (EOF on ctl).
[[noreturn]] void process_mode() {
    setpgid(0, 0);  // a kill of shadecheck's process group does not reach it
    ignore_stop_signals();
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    for (int fd = watchdog::kSpecFd; fd < watchdog::kProcessFds; ++fd)
        fcntl(fd, F_SETFD, FD_CLOEXEC);  // the renderer inherits none of them
    WatchReport rep;
    Spec spec;
    const bool ok = read_spec(watchdog::kSpecFd, spec);
    close(watchdog::kSpecFd);
    if (!ok) {
        rep.bad_spec = 1;
        send_report(rep);
        _exit(0);
    }
    int report[2];
    if (pipe2(report, O_CLOEXEC) != 0) {
        rep.exec_errno = errno;
        send_report(rep);
        _exit(0);
    }
    const pid_t self = getpid();
    const pid_t pid = fork();  // a small, single-threaded process: cheap
    if (pid == 0) exec_child(spec, report[1], self);
    const int fork_errno = errno;
    close(watchdog::kOutFd);
    close(watchdog::kErrFd);
    close(report[1]);
    if (pid < 0) {
        rep.exec_errno = fork_errno;
        send_report(rep);
        _exit(0);
    }
    setpgid(pid, pid);  // also here, so the group exists before we might signal it
    if (read(report[0], &rep.exec_errno, sizeof rep.exec_errno) != sizeof rep.exec_errno)
        rep.exec_errno = 0;
    close(report[0]);
    const int pidfd = int(syscall(SYS_pidfd_open, pid, 0));
    // A timeout beyond ten years is no timeout (and cannot overflow the clock).
    const double t = spec.header.timeout_seconds;
    const double seconds = t > 0 ? (t < 3.2e8 ? t : 3.2e8) : 0.0;
    double deadline = now_seconds() + seconds;
    int event;
    // shadecheck writes 'E' when the batch made progress (the timeout starts
    // again), anything else or EOF to end the tree.
    while ((event = wait_event(pid, pidfd, watchdog::kCtlFd, deadline)) == 2) {
        char byte = 0;
        const ssize_t n = read(watchdog::kCtlFd, &byte, 1);
        if (n < 0 && errno == EINTR) continue;
        if (n != 1 || byte != 'E') break;
        deadline = now_seconds() + seconds;
    }
    if (event == 0) {
        rep.timed_out = 1;
        kill(-pid, SIGTERM);
        fork_safe::signal_children(SIGTERM);
        event = wait_event(pid, pidfd, watchdog::kCtlFd, now_seconds() + 1);
    }
    if (event == 2) rep.killed = 1;
    rep.status = kill_tree(pid);
    send_report(rep);
    _exit(0);
}

/// The scratch folder watchdog: holds the read end of a pipe whose write end
/// only shadecheck holds, and removes `folder` when it reads EOF: when the
/// ScratchFolder is destroyed (the folder is gone already) or when
/// shadecheck dies in any way, kill -9 included.
[[noreturn]] void folder_mode(const char* folder) {
    setpgid(0, 0);  // a kill of shadecheck's process group does not reach it
    ignore_stop_signals();
    char byte;
    for (;;) {
        const ssize_t n = read(watchdog::kFolderPipeFd, &byte, 1);
        if (n == 0 || (n < 0 && errno != EINTR)) break;
    }
    // The renderer may still be writing while its watchdog ends it: retry.
    const timespec nap{0, 100'000'000};
    for (int attempt = 0; attempt < 50 && !fork_safe::remove_tree(folder); ++attempt)
        nanosleep(&nap, nullptr);
    _exit(0);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc == 2 && std::strcmp(argv[1], "process") == 0) process_mode();
    if (argc == 3 && std::strcmp(argv[1], "folder") == 0 && argv[2][0] == '/') folder_mode(argv[2]);
    const char usage[] =
        "shadecheck-watchdog: started by shadecheck only (modes 'process' and 'folder /PATH', "
        "with the descriptors of reference/watchdog_protocol.h)\n";
    (void)!write(2, usage, sizeof usage - 1);
    return 2;
}
