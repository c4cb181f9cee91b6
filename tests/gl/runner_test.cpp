// The GL worker is a process of its own: a worker that crashes, hangs or
// writes the wrong output becomes an Error naming what happened (never a
// crash of shadecheck), and `reference gl` from the command line writes the
// EXR and the fidelity table.
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/gl/gl_support.h"
#include "tests/support/command.h"

namespace shadecheck::test {
namespace {

namespace fs = std::filesystem;

struct StandIn {
    fs::path dir, worker;
    explicit StandIn(const std::string& body) {
        dir = fs::temp_directory_path() / fmt::format("shadecheck-gl-standin-{}", ::getpid());
        fs::create_directories(dir);
        worker = dir / "worker.sh";
        std::ofstream(worker) << "#!/bin/sh\n" << body << "\n";
        ::chmod(worker.c_str(), 0755);
    }
    ~StandIn() { fs::remove_all(dir); }
};

scene::Scene small_scene() {
    scene::Scene s =
        scene::load_scene(fs::path(SHADECHECK_SCENES) / "tessellated-sphere-gouraud.json");
    shrink(s, 24);
    return s;
}

std::string failure_of(const std::string& body, double timeout = 30) {
    StandIn w(body);
    reference::GlOptions o = gl_test_options();
    o.worker = w.worker;
    o.timeout_seconds = timeout;
    try {
        reference::render_gl(exporters::gl::export_scene(small_scene()), o);
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::renderer);
        return e.what();
    }
    FAIL("the stand-in worker did not make render_gl throw");
    return "";
}

TEST_CASE("gl runner: a worker that crashes, hangs or writes the wrong output is an Error") {
    SECTION("a crash (SIGSEGV)") {
        const std::string m = failure_of("echo 'llvmpipe says goodbye' >&2; kill -SEGV $$");
        CHECK_THAT(m, Catch::Contains("signal 11"));
        CHECK_THAT(m, Catch::Contains("llvmpipe says goodbye"));
    }
    SECTION("a hang, stopped by the timeout") {
        CHECK_THAT(failure_of("sleep 30", 1), Catch::Contains("timed out after 1 s"));
    }
    SECTION("output of the wrong size") {
        CHECK_THAT(failure_of("printf 'SCGLOUT1 short' > \"$2\""),
                   Catch::Contains("expected the worker's output of"));
    }
    SECTION("no output at all") {
        CHECK_THAT(failure_of("exit 0"), Catch::Contains("cannot read the GL worker's output"));
    }
    SECTION("a link instead of the output") {
        CHECK_THAT(failure_of("ln -s /dev/zero \"$2\""),
                   Catch::Contains("cannot read the GL worker's output"));
    }
}

TEST_CASE("gl runner: a missing worker names how to build it") {
    reference::GlOptions o;
    o.worker = "/nonexistent/shadecheck-gl-worker";
    CHECK_THROWS_WITH(reference::locate_gl_worker(o), Catch::Contains("expected an executable"));
}

TEST_CASE("gl runner: shadecheck reference gl writes OUT.exr and OUT.fidelity.json") {
    require_gl();
    const fs::path dir =
        fs::temp_directory_path() / fmt::format("shadecheck-gl-cli-{}", ::getpid());
    fs::create_directories(dir);
    const CommandResult r =
        run_command(fmt::format("'{}' reference gl '{}/teapot-gouraud.json' -o '{}'",
                                SHADECHECK_BINARY, SHADECHECK_SCENES, (dir / "t.exr").string()),
                    dir);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("llvmpipe"));
    CHECK(fs::is_regular_file(dir / "t.exr"));
    std::ifstream f(dir / "t.fidelity.json");
    const std::string json((std::istreambuf_iterator<char>(f)), {});
    CHECK_THAT(json, Catch::Contains("\"renderer\": \"gl\""));
    CHECK_THAT(json, Catch::Contains("specular.phong"));  // R·V: unsupported, says why
    fs::remove_all(dir);
}

}  // namespace
}  // namespace shadecheck::test
