#pragma once
// Killing shadecheck mid-render and looking, through /proc, for anything it
// leaves behind: a stand-in renderer that spawns a grandchild which calls
// setsid (escaping any process-group kill), then sleeps.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace shadecheck::test {

/// A /proc file's text, or "" when it cannot be read. A process may end
/// between the open and the read, which then fails with ESRCH (through an
/// ifstream, an exception from basic_filebuf::underflow): that is "gone".
inline std::string read_proc(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return "";
    std::string text;
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            text.clear();
            break;
        }
        if (n == 0) break;
        text.append(buf, std::size_t(n));
    }
    ::close(fd);
    return text;
}

/// The state letter of /proc/PID/stat ('R', 'S', 'Z', ...), or 0 when gone.
inline char process_state(pid_t pid) {
    const std::string text = read_proc("/proc/" + std::to_string(pid) + "/stat");
    const auto paren = text.rfind(')');
    return paren == std::string::npos || paren + 2 >= text.size() ? 0 : text[paren + 2];
}

/// The session id field of /proc/PID/stat, or −1.
inline long session_of(pid_t pid) {
    const std::string text = read_proc("/proc/" + std::to_string(pid) + "/stat");
    const auto paren = text.rfind(')');
    if (paren == std::string::npos) return -1;
    std::istringstream rest(text.substr(paren + 2));
    std::string state;
    long ppid = 0, pgrp = 0, session = -1;
    rest >> state >> ppid >> pgrp >> session;
    return session;
}

/// Running (a zombie has ended; it only waits to be reaped by its parent).
inline bool alive(pid_t pid) {
    const char s = process_state(pid);
    return s != 0 && s != 'Z' && s != 'X';
}

/// Every live process whose command line holds `marker`.
inline std::vector<pid_t> processes_with(const std::string& marker) {
    std::vector<pid_t> found;
    for (const auto& d : std::filesystem::directory_iterator("/proc")) {
        const std::string name = d.path().filename().string();
        if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
        const std::string cmd = read_proc((d.path() / "cmdline").string());
        const pid_t pid = pid_t(std::stol(name));
        if (cmd.find(marker) != std::string::npos && pid != getpid() && alive(pid))
            found.push_back(pid);
    }
    return found;
}

inline std::string slurp_text(const std::filesystem::path& file) {
    std::ifstream f(file);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

inline pid_t read_pid(const std::filesystem::path& file) {
    std::ifstream f(file);
    long pid = 0;
    f >> pid;
    return pid_t(pid);
}

/// Waits until `file` holds a line (a pid); false after `seconds`.
inline bool wait_for_pid_file(const std::filesystem::path& file, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
        if (read_pid(file) > 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

/// A test's own folder: fake/ (stand-in renderers), pids/, tmp/ (TMPDIR for
/// shadecheck, so that its scratch folders are only this test's).
struct TreeFolder {
    std::filesystem::path root;
    explicit TreeFolder(const std::string& tag) {
        root = std::filesystem::temp_directory_path() /
               ("sc-tree-" + tag + "-" + std::to_string(getpid()));
        std::filesystem::remove_all(root);
        for (const char* d : {"fake", "pids", "tmp"}) std::filesystem::create_directories(root / d);
    }
    ~TreeFolder() { std::filesystem::remove_all(root); }
    std::filesystem::path pids() const { return root / "pids"; }
    std::filesystem::path tmp() const { return root / "tmp"; }

    /// fake/NAME: answers --version as POV-Ray 3.7 would; otherwise writes
    /// its pid to pids/child, its parent's to pids/parent, starts a
    /// grandchild in a new session (pids/grandchild) and sleeps.
    std::filesystem::path sleeper(const std::string& name) const {
        const std::filesystem::path exe = root / "fake" / name, p = pids();
        std::ofstream f(exe);
        f << "#!/bin/sh\n"
             "if [ \"$1\" = --version ]; then echo 'POV-Ray 3.7.0.10 (stand-in)'; exit 0; fi\n"
             "setsid sh -c 'echo $$ > \""
          << (p / "grandchild.tmp").string() << "\"; mv \"" << (p / "grandchild.tmp").string()
          << "\" \"" << (p / "grandchild").string()
          << "\"; exec sleep 300' &\n"
             "echo $PPID > '"
          << (p / "parent").string()
          << "'\n"
             "echo $$ > '"
          << (p / "child").string()
          << "'\n"
             "sleep 300 & wait\n";
        f.close();
        std::filesystem::permissions(exe, std::filesystem::perms::owner_all);
        return exe;
    }

    /// The scratch folders shadecheck made under tmp/.
    std::vector<std::string> scratch_folders() const {
        std::vector<std::string> out;
        for (const auto& d : std::filesystem::directory_iterator(tmp()))
            out.push_back(d.path().filename().string());
        return out;
    }
};

/// Starts `binary args...` with TMPDIR=`tmp`, stdout and stderr to files in
/// `log_dir`; returns its pid.
inline pid_t start_program(const std::string& binary, const std::vector<std::string>& args,
                           const std::filesystem::path& tmp, const std::filesystem::path& log_dir) {
    std::vector<std::string> argv = {binary};
    argv.insert(argv.end(), args.begin(), args.end());
    const std::string out = (log_dir / "stdout.txt").string(),
                      err = (log_dir / "stderr.txt").string();
    std::fflush(nullptr);  // else the child's freopen writes our buffered output again
    const pid_t pid = fork();
    if (pid == 0) {
        std::vector<char*> a;
        for (auto& s : argv) a.push_back(s.data());
        a.push_back(nullptr);
        setenv("TMPDIR", tmp.c_str(), 1);
        std::freopen(out.c_str(), "w", stdout);
        std::freopen(err.c_str(), "w", stderr);
        execv(binary.c_str(), a.data());
        _exit(127);
    }
    return pid;
}

/// Seconds until none of `pids` and no process holding `marker` runs, at
/// most `limit`; returns `limit` + 1 when something still runs.
inline double seconds_until_gone(const std::vector<pid_t>& pids, const std::string& marker,
                                 double limit) {
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
        bool any = !processes_with(marker).empty();
        for (pid_t p : pids) any = any || alive(p);
        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (!any) return t;
        if (t > limit) return limit + 1;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

}  // namespace shadecheck::test
