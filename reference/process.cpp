#include "reference/process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "scene/error.h"

namespace shadecheck::reference {

namespace {

using Clock = std::chrono::steady_clock;

std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<char*> c_strings(const std::vector<std::string>& v) {
    std::vector<char*> out;
    for (const std::string& s : v) out.push_back(const_cast<char*>(s.c_str()));
    out.push_back(nullptr);
    return out;
}

/// In the child, between fork and exec: only async-signal-safe calls.
[[noreturn]] void exec_child(const ProcessSpec& spec, char* const* argv, char* const* envp,
                             int out_fd, int err_fd, int report_fd) {
    setpgid(0, 0);
    if (dup2(out_fd, 1) < 0 || dup2(err_fd, 2) < 0 || chdir(spec.cwd.c_str()) != 0) {
        const int e = errno;
        (void)!write(report_fd, &e, sizeof e);
        _exit(127);
    }
    const int devnull = open("/dev/null", O_RDONLY);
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

int open_output(const std::filesystem::path& p) {
    const int fd = open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0)
        throw Error(fmt::format("{}: cannot create the capture file: {}", p.string(),
                                std::strerror(errno)));
    return fd;
}

/// Waits until `pid` has exited (left as a zombie, not reaped, so that its
/// process group cannot be reused before we signal it) or until `deadline`.
bool exited_by(pid_t pid, Clock::time_point deadline) {
    auto nap = std::chrono::microseconds(500);
    for (;;) {
        siginfo_t info{};
        const int r = waitid(P_PID, id_t(pid), &info, WEXITED | WNOHANG | WNOWAIT);
        if (r == 0 && info.si_pid == pid) return true;
        if (r < 0 && errno != EINTR) return true;  // nothing left to wait for
        if (Clock::now() >= deadline) return false;
        std::this_thread::sleep_for(nap);
        nap = std::min(nap * 2, std::chrono::microseconds(20'000));
    }
}

}  // namespace

ProcessResult run_process(const ProcessSpec& spec) {
    if (spec.argv.empty()) throw Error("run_process: expected a program to run, got none");
    const std::vector<char*> argv = c_strings(spec.argv), envp = c_strings(spec.env);
    const int out_fd = open_output(spec.stdout_file), err_fd = open_output(spec.stderr_file);
    int report[2];
    if (pipe2(report, O_CLOEXEC) != 0) throw Error(fmt::format("pipe: {}", std::strerror(errno)));
    const auto start = Clock::now();
    const pid_t pid = fork();
    if (pid == 0) exec_child(spec, argv.data(), envp.data(), out_fd, err_fd, report[1]);
    close(out_fd);
    close(err_fd);
    close(report[1]);
    if (pid < 0) {
        close(report[0]);
        throw Error(
            fmt::format("{}: cannot start: fork failed: {}", spec.argv[0], std::strerror(errno)));
    }
    setpgid(pid, pid);  // also here, so the group exists before we might signal it
    int child_errno = 0;
    const bool exec_failed =
        read(report[0], &child_errno, sizeof child_errno) == sizeof child_errno;
    close(report[0]);
    ProcessResult r;
    const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(spec.timeout_seconds));
    if (!exited_by(pid, deadline)) {
        r.timed_out = true;
        kill(-pid, SIGTERM);
        if (!exited_by(pid, Clock::now() + std::chrono::seconds(1))) kill(-pid, SIGKILL);
    }
    kill(-pid, SIGKILL);  // anything left in the group; the leader is not reaped yet
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (exec_failed)
        throw Error(fmt::format("{}: cannot run: {}", spec.argv[0], std::strerror(child_errno)));
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    r.out = slurp(spec.stdout_file);
    r.err = slurp(spec.stderr_file);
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
        out += (out.empty() ? "" : " | ") + lines[i];
    return out;
}

std::filesystem::path find_on_path(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/local/bin:/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        const std::size_t end = std::min(dirs.find(':', start), dirs.size());
        const std::filesystem::path candidate = std::filesystem::path(dirs.substr(start, end - start)) / program;
        if (end > start && access(candidate.c_str(), X_OK) == 0 && std::filesystem::is_regular_file(candidate))
            return std::filesystem::absolute(candidate);
        start = end + 1;
    }
    return {};
}

}  // namespace shadecheck::reference
