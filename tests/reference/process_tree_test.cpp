// Nothing outlives shadecheck: a POV-Ray stand-in whose grandchild calls
// setsid (so no process-group kill reaches it) is ended with its whole tree,
// and the scratch folder removed, when the render ends, times out, or when
// shadecheck gets SIGTERM, SIGINT or SIGKILL mid-render; checked in /proc.
#include <fmt/format.h>

#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "tests/reference/process_tree_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

/// What a kill of shadecheck mid-render left behind.
struct Aftermath {
    int status = 0;
    double seconds_to_clean = 0;  ///< until no process and no scratch folder is left
    std::vector<std::string> scratch_before, scratch_after;
    std::string err;
    bool grandchild_in_own_session = false;
};

Aftermath kill_mid_render(const test::TreeFolder& t, const std::vector<std::string>& args,
                          int sig) {
    const pid_t sc = test::start_program(SHADECHECK_BINARY, args, t.tmp(), t.root);
    REQUIRE(sc > 0);
    const bool started = test::wait_for_pid_file(t.pids() / "grandchild", 30) &&
                         test::wait_for_pid_file(t.pids() / "child", 5);
    Aftermath a;
    a.scratch_before = t.scratch_folders();
    const pid_t child = test::read_pid(t.pids() / "child"),
                grandchild = test::read_pid(t.pids() / "grandchild"),
                parent = test::read_pid(t.pids() / "parent");
    a.grandchild_in_own_session = test::session_of(grandchild) != test::session_of(child) &&
                                  test::session_of(grandchild) == grandchild;
    kill(sc, sig);
    while (waitpid(sc, &a.status, 0) < 0 && errno == EINTR) {
    }
    a.err = test::slurp_text(t.root / "stderr.txt");
    REQUIRE(started);
    const auto start = std::chrono::steady_clock::now();
    const double procs = test::seconds_until_gone({child, grandchild, parent}, t.root.string(), 5);
    while (!t.scratch_folders().empty() &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(5))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    a.scratch_after = t.scratch_folders();
    a.seconds_to_clean = std::max(
        procs, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    // Leave nothing behind even when the check fails.
    for (pid_t p : {child, grandchild, parent})
        if (test::alive(p)) kill(p, SIGKILL);
    return a;
}

std::vector<std::string> povray_args(const test::TreeFolder& t, const fs::path& fake) {
    return {"reference",
            "povray",
            std::string(SHADECHECK_SCENES) + "/ambient-only.json",
            "-o",
            (t.root / "out.exr").string(),
            "--povray",
            fake.string(),
            "--timeout",
            "600"};
}

}  // namespace

TEST_CASE(
    "process tree: SIGTERM to shadecheck mid-render ends POV-Ray's tree, setsid grandchild too, "
    "removes the scratch folder, and ends shadecheck by SIGTERM") {
    const test::TreeFolder t("term");
    const Aftermath a = kill_mid_render(t, povray_args(t, t.sleeper("povray")), SIGTERM);
    INFO(a.err);
    CHECK(a.grandchild_in_own_session);  // the stand-in really escapes a group kill
    CHECK(a.scratch_before.size() == 1);
    CHECK(WIFSIGNALED(a.status));
    CHECK(WTERMSIG(a.status) == SIGTERM);  // a shell shows 143
    CHECK_THAT(a.err, Catch::Contains("interrupted by SIGTERM"));
    CHECK(a.scratch_after.empty());
    CHECK(a.seconds_to_clean < 2);
}

TEST_CASE(
    "process tree: SIGINT (Ctrl-C) to shadecheck mid-render ends the tree and ends shadecheck by "
    "SIGINT") {
    const test::TreeFolder t("int");
    const Aftermath a = kill_mid_render(t, povray_args(t, t.sleeper("povray")), SIGINT);
    INFO(a.err);
    CHECK(a.grandchild_in_own_session);
    CHECK(WIFSIGNALED(a.status));
    CHECK(WTERMSIG(a.status) == SIGINT);  // a shell shows 130
    CHECK(a.scratch_after.empty());
    CHECK(a.seconds_to_clean < 2);
}

TEST_CASE(
    "process tree: SIGKILL to shadecheck mid-render leaves no process of the tree and no scratch "
    "folder") {
    const test::TreeFolder t("kill");
    const Aftermath a = kill_mid_render(t, povray_args(t, t.sleeper("povray")), SIGKILL);
    CHECK(a.grandchild_in_own_session);
    CHECK(a.scratch_before.size() == 1);
    CHECK(WIFSIGNALED(a.status));
    CHECK(WTERMSIG(a.status) == SIGKILL);
    CHECK(a.scratch_after.empty());
    CHECK(a.seconds_to_clean < 2);
}

TEST_CASE("process tree: a grandchild that calls setsid is ended when the renderer exits") {
    const test::TreeFolder t("exit");
    const fs::path g = t.pids() / "grandchild";
    const reference::ScratchFolder sb("povray");
    const std::string script = fmt::format(
        "setsid sh -c 'echo $$ > {0}.tmp; mv {0}.tmp {0}; exec sleep 300' & "
        "while [ ! -s {0} ]; do sleep 0.01; done; exit 0",
        g.string());
    const reference::ProcessResult r = reference::run_process({{"/bin/sh", "-c", script},
                                                               sb.environment(),
                                                               sb.work(),
                                                               sb.out() / "o",
                                                               sb.out() / "e",
                                                               30});
    CHECK(r.exit_code == 0);
    const pid_t gp = test::read_pid(g);
    REQUIRE(gp > 0);
    CHECK_FALSE(test::alive(gp));  // already reaped when run_process returns
}

TEST_CASE("process tree: at the timeout a grandchild that calls setsid is ended too") {
    const test::TreeFolder t("timeout");
    const fs::path g = t.pids() / "grandchild";
    const reference::ScratchFolder sb("povray");
    const std::string script = fmt::format(
        "setsid sh -c 'echo $$ > {0}.tmp; mv {0}.tmp {0}; exec sleep 300' & sleep 300", g.string());
    const auto start = std::chrono::steady_clock::now();
    const reference::ProcessResult r = reference::run_process({{"/bin/sh", "-c", script},
                                                               sb.environment(),
                                                               sb.work(),
                                                               sb.out() / "o",
                                                               sb.out() / "e",
                                                               1});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(r.timed_out);
    CHECK(seconds < 5);
    const pid_t gp = test::read_pid(g);
    REQUIRE(gp > 0);
    CHECK_FALSE(test::alive(gp));
}

TEST_CASE(
    "process tree: a scratch folder is removed by its watchdog when its owner dies by SIGKILL "
    "between renders") {
    const test::TreeFolder t("sandbox");
    const fs::path marker = t.pids() / "root";
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        // A child that makes a scratch folder, says where, and waits to be killed.
        setenv("TMPDIR", t.tmp().c_str(), 1);
        const reference::ScratchFolder sb("povray");
        std::ofstream(marker) << sb.root().string() << "\n";
        for (;;) pause();
    }
    REQUIRE(pid > 0);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!fs::exists(marker) && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    REQUIRE(t.scratch_folders().size() == 1);
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    const auto start = std::chrono::steady_clock::now();
    while (!t.scratch_folders().empty() &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(5))
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    CHECK(t.scratch_folders().empty());
}

TEST_CASE(
    "process tree: the renderer inherits only stdin, stdout and stderr, none of the watchdogs' "
    "pipes") {
    const reference::ScratchFolder sb("povray");
    const reference::ProcessResult r = reference::run_process({{"/bin/sh", "-c", "ls /proc/$$/fd"},
                                                               sb.environment(),
                                                               sb.work(),
                                                               sb.out() / "o",
                                                               sb.out() / "e",
                                                               30});
    CHECK(r.exit_code == 0);
    CHECK(r.out == "0\n1\n2\n");
}
