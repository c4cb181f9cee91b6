// The control pipe to the renderer's watchdog: shadecheck writes a byte to
// it when a batch made progress ('E', the timeout starts again). The
// renderer may end, and its watchdog with it, while shadecheck is busy with
// the progress it found; the byte then meets a closed pipe. That must be an
// ignored EPIPE, not a SIGPIPE that ends shadecheck (it did: validate exited
// 141 once the GL batch read each output inside `progressed`).
#include <signal.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <thread>

#include "reference/process.h"

namespace shadecheck::test {
namespace {

namespace fs = std::filesystem;

TEST_CASE("run_process: a progress byte to a watchdog that has just ended is no SIGPIPE") {
    // SIGPIPE's default action, whatever the test runner set.
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    struct sigaction before {};
    sigaction(SIGPIPE, &dfl, &before);
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-pipe-test-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    int calls = 0;
    reference::ProcessSpec spec{{"/bin/sleep", "0.15"}, {}, dir, dir / "out", dir / "err", 30};
    // Called after 100 ms while the renderer still sleeps; it returns only
    // once the renderer (0.15 s) and the watchdog have ended.
    spec.progressed = [&] {
        ++calls;
        std::this_thread::sleep_for(std::chrono::milliseconds(600));
        return true;
    };
    const reference::ProcessResult r = reference::run_process(spec);
    sigaction(SIGPIPE, &before, nullptr);
    fs::remove_all(dir);
    CHECK(calls >= 1);
    CHECK(r.exit_code == 0);
    CHECK_FALSE(r.timed_out);
    // The SIGPIPE was taken, not left pending for the next unblock.
    sigset_t pending;
    sigpending(&pending);
    CHECK_FALSE(sigismember(&pending, SIGPIPE));
}

}  // namespace
}  // namespace shadecheck::test
