// Nothing outlives shadecheck when Blender runs: a Blender stand-in whose
// grandchild calls setsid is ended with its whole tree, and the scratch
// folder removed, when shadecheck gets SIGTERM or SIGKILL mid-render.
#include "tests/reference/process_tree_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

namespace {

struct Outcome {
    int status = 0;
    bool escaped_session = false;
    std::size_t scratch_before = 0, scratch_after = 0;
    double seconds = 0;
    std::string err;
};

Outcome kill_blender_mid_render(const test::TreeFolder& t, int sig) {
    const fs::path fake = t.sleeper("blender");
    const pid_t sc = test::start_program(
        SHADECHECK_BINARY,
        {"reference", "blender", std::string(SHADECHECK_SCENES) + "/ambient-only.json", "-o",
         (t.root / "out.exr").string(), "--blender", fake.string()},
        t.tmp(), t.root);
    REQUIRE(sc > 0);
    const bool started = test::wait_for_pid_file(t.pids() / "grandchild", 30) &&
                         test::wait_for_pid_file(t.pids() / "child", 5);
    Outcome o;
    o.scratch_before = t.scratch_folders().size();
    const pid_t child = test::read_pid(t.pids() / "child"),
                grandchild = test::read_pid(t.pids() / "grandchild"),
                parent = test::read_pid(t.pids() / "parent");
    o.escaped_session = test::session_of(grandchild) == grandchild;
    kill(sc, sig);
    while (waitpid(sc, &o.status, 0) < 0 && errno == EINTR) {
    }
    o.err = test::slurp_text(t.root / "stderr.txt");
    REQUIRE(started);
    const auto start = std::chrono::steady_clock::now();
    const double procs = test::seconds_until_gone({child, grandchild, parent}, t.root.string(), 5);
    while (!t.scratch_folders().empty() &&
           std::chrono::steady_clock::now() - start < std::chrono::seconds(5))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    o.scratch_after = t.scratch_folders().size();
    o.seconds = std::max(
        procs, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    for (pid_t p : {child, grandchild, parent})
        if (test::alive(p)) kill(p, SIGKILL);
    return o;
}

}  // namespace

TEST_CASE(
    "blender process tree: SIGTERM mid-render ends Blender's tree, setsid grandchild too, removes "
    "the scratch folder, ends shadecheck by SIGTERM") {
    const test::TreeFolder t("blender-term");
    const Outcome o = kill_blender_mid_render(t, SIGTERM);
    INFO(o.err);
    CHECK(o.escaped_session);
    CHECK(o.scratch_before == 1);
    CHECK(WIFSIGNALED(o.status));
    CHECK(WTERMSIG(o.status) == SIGTERM);
    CHECK(o.scratch_after == 0);
    CHECK(o.seconds < 2);
}

TEST_CASE(
    "blender process tree: SIGKILL mid-render leaves no process of the tree and no scratch "
    "folder") {
    const test::TreeFolder t("blender-kill");
    const Outcome o = kill_blender_mid_render(t, SIGKILL);
    CHECK(o.escaped_session);
    CHECK(o.scratch_before == 1);
    CHECK(WTERMSIG(o.status) == SIGKILL);
    CHECK(o.scratch_after == 0);
    CHECK(o.seconds < 2);
}
