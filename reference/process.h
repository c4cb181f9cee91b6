#pragma once
/// Running an external renderer: its own process group, a chosen working
/// folder and environment, output captured to files, and a timeout that
/// ends the whole group. Each renderer runs under a watchdog process, the
/// small executable shadecheck-watchdog (reference/watchdog_main.cpp),
/// started with posix_spawn: shadecheck itself never forks.
#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace shadecheck::reference {

struct ProcessSpec {
    std::vector<std::string> argv;  ///< argv[0] is an absolute path (no PATH search)
    std::vector<std::string> env;   ///< the child's whole environment, "KEY=VALUE"
    std::filesystem::path cwd;
    std::filesystem::path stdout_file, stderr_file;  ///< created or truncated
    double timeout_seconds = 600;
    /// RLIMIT_AS for the child in bytes; 0 leaves it unlimited.
    unsigned long long memory_limit_bytes = 0;
    /// Polled about every 100 ms while the renderer runs; each time it returns
    /// true the timeout starts again. A batch (one process rendering several
    /// scenes) returns true when one more scene is done, so that each scene
    /// gets the whole timeout and a hanging one is stopped as a single
    /// render would be.
    std::function<bool()> progressed = {};
};

struct ProcessResult {
    int exit_code = -1;  ///< when it exited normally, else −1
    int signal = 0;      ///< the signal that ended it, else 0
    bool timed_out = false;
    double seconds = 0;  ///< wall time from start to reaping
    std::string out, err;
};

/// Runs the process to completion or until the timeout, then SIGTERM and,
/// one second later, SIGKILL to its whole process group (the timeout starts
/// again whenever `progressed` says so). Throws Error when
/// it cannot be started (naming argv[0] and the reason), when an argument,
/// the environment or the working folder holds a NUL byte, or when the
/// watchdog executable is not found (locate_watchdog).
ProcessResult run_process(const ProcessSpec& spec);

/// The watchdog executable: shadecheck-watchdog beside /proc/self/exe, else
/// the one this build made (its path compiled in). Throws Error naming both
/// places and the target to build when neither is an executable file.
std::filesystem::path locate_watchdog();
/// The same with both places given (`self_exe`: the running executable).
std::filesystem::path locate_watchdog(const std::filesystem::path& self_exe,
                                      const std::filesystem::path& built);

/// Starts `program args...` with posix_spawn (no copy of this process's
/// address space) in a process group of its own, with an empty signal mask,
/// every signal at its default action, an empty environment, /dev/null as
/// 0, 1 and 2, and `fds[k]` as descriptor 3 + k, nothing else open. Every
/// `fds[k]` must be at least 3 + fds.size(). Returns the pid, or −errno.
pid_t spawn_watchdog(const std::filesystem::path& program, const std::vector<std::string>& args,
                     const std::vector<int>& fds);

/// The last `n` non-empty lines of `text`, trimmed, joined with " | ".
std::string last_lines(const std::string& text, std::size_t n);

/// The absolute path of an executable regular file `program` in a folder of
/// $PATH (default /usr/local/bin:/usr/bin:/bin), or empty.
std::filesystem::path find_on_path(const std::string& program);

}  // namespace shadecheck::reference
