#pragma once
/// Running a command from a test as a user runs it: its exit status, its
/// standard output and its standard error, through the shell.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace shadecheck::test {

struct CommandResult {
    int exit_code;  ///< -1 when the command did not exit normally (a signal)
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

/// A folder of this test process, made once: TMPDIR/shadecheck-TAG-PID.
inline std::filesystem::path scratch_dir(const std::string& tag) {
    const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                    ("shadecheck-" + tag + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
}

/// TMPDIR/shadecheck-TAG-PID/NAME, emptied first: a fresh folder for one test case.
inline std::filesystem::path fresh_dir(const std::string& tag, const std::string& name) {
    const std::filesystem::path d = scratch_dir(tag) / name;
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

/// Runs `command` with /bin/sh; stderr goes through a file in `scratch`.
inline CommandResult run_command(const std::string& command, const std::filesystem::path& scratch) {
    const std::filesystem::path err = scratch / "stderr.txt";
    const std::string cmd = command + " 2>'" + err.string() + "'";
    FILE* pipe = popen(cmd.c_str(), "r");
    REQUIRE(pipe);
    std::string out;
    char buf[4096];
    while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    const int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, slurp(err)};
}

/// `binary ARGS`, the binary quoted.
inline CommandResult run_program(const std::string& binary, const std::string& args,
                                 const std::filesystem::path& scratch) {
    return run_command("'" + binary + "' " + args, scratch);
}

}  // namespace shadecheck::test
