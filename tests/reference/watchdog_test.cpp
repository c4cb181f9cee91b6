// The watchdog executable (reference/watchdog_main.cpp): what runs between
// shadecheck and a renderer is shadecheck-watchdog, spawned (shadecheck never
// forks a copy of itself), and the renderer gets exactly the arguments, the
// environment, the folder, the limits and the signals it was given; a
// missing watchdog, a spec it cannot read, and its own death are reported.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cstring>

#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "reference/watchdog_protocol.h"
#include "tests/reference/process_tree_support.h"
#include "tests/support/error_of.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using test::error_of;

namespace {

/// The fields of /proc/PID/stat after the name: state, ppid, pgrp, ...
std::vector<std::string> stat_fields(const std::string& stat) {
    const auto paren = stat.rfind(')');
    std::istringstream rest(paren == std::string::npos ? "" : stat.substr(paren + 2));
    std::vector<std::string> out;
    for (std::string f; rest >> f;) out.push_back(f);
    return out;
}

/// `argv` run under the watchdog in a fresh scratch folder (its environment).
reference::ProcessResult run(const std::vector<std::string>& argv, double timeout = 30) {
    const reference::ScratchFolder sb("povray");
    return reference::run_process(
        {argv, sb.environment(), sb.work(), sb.out() / "o", sb.out() / "e", timeout});
}

std::string joined_with_nul(const std::vector<std::string>& words) {
    std::string out;
    for (const std::string& w : words) out += w + '\0';
    return out;
}

/// Words no shell and no splitting on spaces would keep intact.
std::vector<std::string> awkward_words() {
    return {"with space",
            "it's \"quoted\" 'twice'",
            "new\nline",
            "\xff\xfe not UTF-8 \xc3",
            "",
            "--",
            "-x",
            "$HOME `id` $(id) ; | & > < *",
            "back\\slash\\",
            "\ttab\r",
            std::string(100'000, 'a')};  // beyond a pipe's 64 KiB
}

}  // namespace

TEST_CASE(
    "watchdog: the renderer's parent is the shadecheck-watchdog executable, spawned by this "
    "process, each in a process group of its own") {
    const reference::ProcessResult r =
        run({"/bin/sh", "-c", "readlink /proc/$PPID/exe; cat /proc/$PPID/stat /proc/$$/stat"});
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    std::istringstream lines(r.out);
    std::string exe, watchdog_stat, renderer_stat;
    std::getline(lines, exe);
    std::getline(lines, watchdog_stat);
    std::getline(lines, renderer_stat);
    // Not a fork of this test program: the small executable itself.
    CHECK(fs::path(exe).filename() == reference::watchdog::kName);
    CHECK(fs::equivalent(exe, reference::locate_watchdog()));
    CHECK_FALSE(fs::equivalent(exe, "/proc/self/exe"));
    const auto w = stat_fields(watchdog_stat), p = stat_fields(renderer_stat);
    REQUIRE(w.size() > 3);
    REQUIRE(p.size() > 3);
    CHECK(w[1] == std::to_string(getpid()));   // the watchdog's parent: us
    CHECK(w[2] != std::to_string(getpgrp()));  // its own group (a kill of ours misses it)
    const pid_t watchdog_pid = pid_t(std::stol(p[1]));
    CHECK(w[2] == std::to_string(watchdog_pid));
    const std::string renderer_pid = renderer_stat.substr(0, renderer_stat.find(' '));
    CHECK(p[2] == renderer_pid);  // the renderer leads its own group
}

TEST_CASE("watchdog: a scratch folder's watchdog is the shadecheck-watchdog executable too") {
    const reference::ScratchFolder sb("povray");
    // posix_spawn returns once the exec has begun; its arguments show a moment later.
    std::vector<pid_t> holders;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while ((holders = test::processes_with(sb.root().string())).empty() &&
           std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    REQUIRE(holders.size() == 1);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/" + std::to_string(holders[0]) + "/exe", ec);
    CHECK(exe.filename() == reference::watchdog::kName);
    const auto f = stat_fields(test::slurp_text("/proc/" + std::to_string(holders[0]) + "/stat"));
    REQUIRE(f.size() > 2);
    CHECK(f[1] == std::to_string(getpid()));
    CHECK(f[2] == std::to_string(holders[0]));  // its own process group
}

TEST_CASE(
    "watchdog: arguments with spaces, quotes, newlines, non-UTF-8 bytes, empty ones and 100 kB "
    "reach the renderer byte for byte") {
    std::vector<std::string> argv = {"/bin/sh", "-c", "cat /proc/$$/cmdline", "sh"};
    for (const std::string& w : awkward_words()) argv.push_back(w);
    const reference::ProcessResult r = run(argv);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out == joined_with_nul(argv));
}

TEST_CASE(
    "watchdog: the environment reaches the renderer byte for byte, as given and nothing "
    "else") {
    const reference::ScratchFolder sb("povray");
    std::vector<std::string> env;
    char name = 'A';
    for (const std::string& w : awkward_words()) env.push_back(std::string(1, name++) + "=" + w);
    env.push_back("EQUALS==x=y");
    const reference::ProcessResult r = reference::run_process(
        {{"/bin/cat", "/proc/self/environ"}, env, sb.work(), sb.out() / "o", sb.out() / "e", 30});
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out == joined_with_nul(env));
}

TEST_CASE("watchdog: the renderer runs in the folder given, whatever bytes its name holds") {
    const test::TreeFolder t("cwd");
    const fs::path odd = t.root / "with space\nnew line 'q' \xff";
    fs::create_directories(odd);
    const reference::ScratchFolder sb("povray");
    const reference::ProcessResult r = reference::run_process(
        {{"/bin/pwd", "-P"}, sb.environment(), odd, sb.out() / "o", sb.out() / "e", 30});
    CHECK(r.exit_code == 0);
    CHECK(r.out == fs::canonical(odd).string() + "\n");
}

TEST_CASE(
    "watchdog: the renderer gets the memory limit, no core files, no blocked and no ignored "
    "signals") {
    // Block and ignore signals here: none of it may reach the renderer.
    sigset_t usr1, old_mask;
    sigemptyset(&usr1);
    sigaddset(&usr1, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &usr1, &old_mask);
    const auto old_usr2 = signal(SIGUSR2, SIG_IGN);
    const reference::ScratchFolder sb("povray");
    const reference::ProcessResult r = reference::run_process(
        {{"/bin/sh", "-c", "ulimit -v; ulimit -c; exec grep -E '^Sig(Blk|Ign)' /proc/self/status"},
         sb.environment(),
         sb.work(),
         sb.out() / "o",
         sb.out() / "e",
         30,
         3ull << 30});
    signal(SIGUSR2, old_usr2);
    pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.out == "3145728\n0\nSigBlk:\t0000000000000000\nSigIgn:\t0000000000000000\n");
}

TEST_CASE(
    "watchdog: a missing watchdog executable is an error naming where it looked and the fix") {
    const std::string msg = error_of([] {
        reference::locate_watchdog("/nonexistent/bin/shadecheck",
                                   "/nonexistent/build/shadecheck-watchdog");
    });
    CHECK_THAT(
        msg, Catch::Contains("shadecheck-watchdog: not found beside /nonexistent/bin/shadecheck"));
    CHECK_THAT(msg, Catch::Contains("'/nonexistent/build/shadecheck-watchdog'"));
    CHECK_THAT(msg, Catch::Contains("build the target shadecheck-watchdog"));

    // Beside the running executable first, then the built one; only an executable file counts.
    const test::TreeFolder t("locate");
    const fs::path self = t.root / "bin" / "shadecheck",
                   beside = t.root / "bin" / "shadecheck-watchdog",
                   built = t.root / "build" / "shadecheck-watchdog";
    fs::create_directories(self.parent_path());
    fs::create_directories(built.parent_path());
    for (const fs::path& p : {beside, built}) std::ofstream(p) << "#!/bin/sh\n";
    fs::permissions(built, fs::perms::owner_all);
    CHECK(reference::locate_watchdog(self, built) == built);  // `beside` is not executable
    fs::permissions(beside, fs::perms::owner_all);
    CHECK(reference::locate_watchdog(self, built) == beside);
    fs::remove(beside);
    fs::create_directories(beside);  // a folder of that name is not the watchdog
    CHECK(reference::locate_watchdog(self, built) == built);
}

TEST_CASE("watchdog: a spec it cannot read is reported, and nothing runs") {
    const fs::path exe = reference::locate_watchdog();
    for (const std::string& spec :
         {std::string("not a spec"), std::string(sizeof(reference::watchdog::SpecHeader), '\0'),
          std::string(reinterpret_cast<const char*>(&reference::watchdog::kMagic), 4) +
              std::string(60, '\x7f')}) {
        const int mem = memfd_create("spec", MFD_CLOEXEC);
        REQUIRE(mem >= 0);
        REQUIRE(write(mem, spec.data(), spec.size()) == ssize_t(spec.size()));
        int ctl[2], status[2];
        REQUIRE(pipe2(ctl, O_CLOEXEC) == 0);
        REQUIRE(pipe2(status, O_CLOEXEC) == 0);
        const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
        std::vector<int> fds;
        for (int fd : {mem, null, null, ctl[0], status[1]})
            fds.push_back(fcntl(fd, F_DUPFD_CLOEXEC, 100));
        const pid_t pid = reference::spawn_watchdog(exe, {"process"}, fds);
        for (int fd : fds) close(fd);
        for (int fd : {mem, null, ctl[0], status[1]}) close(fd);
        REQUIRE(pid > 0);
        reference::watchdog::WatchReport rep;
        const ssize_t n = read(status[0], &rep, sizeof rep);
        int st = 0;
        waitpid(pid, &st, 0);
        close(ctl[1]);
        close(status[0]);
        CHECK(n == ssize_t(sizeof rep));
        CHECK(rep.bad_spec == 1);
        CHECK(WIFEXITED(st));
    }
    // Run by hand, it says what it is for.
    const test::TreeFolder t("usage");
    const pid_t pid = test::start_program(exe.string(), {}, t.tmp(), t.root);
    int st = 0;
    waitpid(pid, &st, 0);
    CHECK(WIFEXITED(st));
    CHECK(WEXITSTATUS(st) == 2);
    CHECK_THAT(test::slurp_text(t.root / "stderr.txt"),
               Catch::Contains("started by shadecheck only"));
}

TEST_CASE(
    "watchdog: a watchdog killed mid-run is reported as such, and its renderer dies with it "
    "(PR_SET_PDEATHSIG)") {
    const test::TreeFolder t("pdeath");
    const fs::path pid_file = t.pids() / "renderer";
    const std::string msg = error_of([&] {
        run({"/bin/sh", "-c",
             fmt::format("echo $$ > '{}'; kill -9 $PPID; exec sleep 300", pid_file.string())});
    });
    CHECK_THAT(msg, Catch::Contains("/bin/sh: the watchdog process ended without a report"));
    const pid_t renderer = test::read_pid(pid_file);
    REQUIRE(renderer > 0);
    CHECK(test::seconds_until_gone({renderer}, "\x01never", 2) <= 2);
}

TEST_CASE("watchdog: a program that cannot run, and a NUL byte no program can receive") {
    CHECK_THAT(error_of([] { run({"/nonexistent/x"}); }),
               Catch::Contains("/nonexistent/x: cannot run: No such file or directory"));
    CHECK_THAT(error_of([] {
                   run({"/bin/echo", std::string("a\0b", 3)});
               }),
               Catch::Contains("/bin/echo: argument 1 holds a NUL byte"));
}

TEST_CASE(
    "watchdog: progress restarts the timeout, and progress reported as the renderer ends does "
    "not end shadecheck by SIGPIPE") {
    const reference::ScratchFolder sb("povray");
    reference::ProcessSpec spec{{"/bin/sleep", "1.2"}, sb.environment(), sb.work(),
                                sb.out() / "o",        sb.out() / "e",   0.5};
    const reference::ProcessResult stopped = reference::run_process(spec);
    CHECK(stopped.timed_out);
    spec.progressed = [] { return true; };
    const reference::ProcessResult kept = reference::run_process(spec);
    CHECK_FALSE(kept.timed_out);
    CHECK(kept.exit_code == 0);
    // A slow progress check that says "yes" just after the watchdog has gone
    // (the renderer ends 120 ms in; the check runs from 100 to 150 ms).
    for (int k = 0; k < 5; ++k) {
        spec.argv = {"/bin/sleep", "0.12"};
        spec.progressed = [] {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            return true;
        };
        CHECK(reference::run_process(spec).exit_code == 0);
    }
}
