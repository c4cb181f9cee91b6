// Running POV-Ray safely: what is refused before it runs, what a failure or
// a timeout reports, the scratch HOME and its povray.conf, and the fact that
// POV-Ray 3.7.0.10 does not enforce that conf (so the vocabulary check must).
#include <unistd.h>

#include <chrono>
#include <fstream>

#include "exporters/povray/vocabulary.h"
#include "reference/process.h"
#include "reference/scratch_folder.h"
#include "tests/reference/povray_support.h"
#include "tests/support/error_of.h"

using namespace shadecheck;
namespace fs = std::filesystem;
using test::error_of;

namespace {

const char* kCamera = "camera { location <0, 0, -5> look_at <0, 0, 0> }\n";

exporters::povray::Export raw_export(const std::string& pov) {
    exporters::povray::Export e;
    e.name = "raw";
    e.width = e.height = 8;
    e.pov = pov;
    e.passes = {{0, "the whole scene"}};
    return e;
}

}  // namespace

TEST_CASE("povray runner: a missing POV-Ray names the Debian package") {
    reference::PovrayOptions o;
    o.povray = "/nonexistent/bin/povray";
    const std::string msg = error_of([&] { reference::find_povray(o); });
    CHECK_THAT(msg, Catch::Contains("apt-get install povray"));
    CHECK_THAT(msg, Catch::Contains("/nonexistent/bin/povray"));
}

TEST_CASE("povray runner: a POV-Ray other than 3.7 is refused") {
    const fs::path fake =
        fs::temp_directory_path() / ("shadecheck-fake-povray-" + std::to_string(getpid()));
    {
        std::ofstream f(fake);
        f << "#!/bin/sh\necho 'POV-Ray 3.6.1 (fake)'\n";
    }
    fs::permissions(fake, fs::perms::owner_all);
    reference::PovrayOptions o;
    o.povray = fake;
    const std::string msg = error_of([&] { reference::find_povray(o); });
    fs::remove(fake);
    CHECK_THAT(msg, Catch::Contains("expected POV-Ray 3.7"));
    CHECK_THAT(msg, Catch::Contains("3.6.1"));
}

TEST_CASE("povray runner: SDL outside the exporter's vocabulary never reaches POV-Ray") {
    for (const std::string& bad :
         {std::string("#fopen F \"/tmp/x\" write\n"), std::string("#include \"/etc/passwd\"\n"),
          std::string("global_settings { photons { count 10 save_file x } }\n"),
          std::string("#declare A = concat(chr(47), chr(116));\n"),
          std::string("/* */ sphere {0, 1}\n"), std::string("// ok\r#fopen F x write\n")}) {
        INFO(bad);
        CHECK(exporters::povray::foreign_token(bad));
        const std::string msg = error_of(
            [&] { reference::render_povray(raw_export(kCamera + bad), test::test_options()); });
        CHECK_THAT(msg, Catch::Contains("refusing to run it"));
    }
}

TEST_CASE("povray runner: every built-in export keeps to the vocabulary") {
    for (const auto& f : fs::directory_iterator(SHADECHECK_SCENES)) {
        if (f.path().extension() != ".json") continue;
        const auto e = exporters::povray::export_scene(scene::load_scene(f.path()));
        INFO(f.path().filename().string()
             << ": " << exporters::povray::foreign_token(e.pov).value_or(""));
        CHECK_FALSE(exporters::povray::foreign_token(e.pov));
    }
}

TEST_CASE("povray runner: a parse error shows POV-Ray's last lines") {
    test::require_povray();
    const std::string msg = error_of([&] {
        reference::render_povray(
            raw_export("#version 3.7;\n" + std::string(kCamera) + "sphere { <0, 0, 0> }\n"),
            test::test_options());
    });
    CHECK_THAT(msg, Catch::Contains("failed (exit code"));
    CHECK_THAT(msg, Catch::Contains("Parse Error"));
}

namespace {

/// A stand-in `povray` that reports 3.7 and then never finishes.
fs::path hanging_povray() {
    const fs::path fake =
        fs::temp_directory_path() / ("shadecheck-hanging-povray-" + std::to_string(getpid()));
    std::ofstream f(fake);
    f << "#!/bin/sh\n"
         "if [ \"$1\" = --version ]; then echo 'POV-Ray 3.7.0.10 (hangs)'; exit 0; fi\n"
         "echo 'Parsing...' >&2\nsleep 30 & wait\n";
    f.close();
    fs::permissions(fake, fs::perms::owner_all);
    return fake;
}

}  // namespace

TEST_CASE("povray runner: a render that runs too long is stopped at the timeout, group and all") {
    reference::PovrayOptions o = test::test_options();
    o.povray = hanging_povray();
    o.timeout_seconds = 1.5;
    const auto start = std::chrono::steady_clock::now();
    const std::string msg = error_of([&] {
        reference::render_povray(
            exporters::povray::export_scene(test::load_data_scene("povray/clean.json")), o);
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fs::remove(o.povray);
    CHECK_THAT(msg, Catch::Contains("timed out after 1.5 s"));
    CHECK_THAT(msg, Catch::Contains("Parsing..."));  // the renderer's last words
    CHECK(seconds < 10);                             // SIGTERM reached the sleeping child too
}

TEST_CASE("povray runner: POV-Ray's worker-startup timeout is retried, and only that failure") {
    // A stand-in that fails its first render the way POV-Ray 3.7 does when its
    // worker thread starts late on a loaded machine, then is the real POV-Ray.
    const reference::PovrayInstall real = test::require_povray();
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-late-povray-" + std::to_string(getpid()));
    fs::create_directories(dir);
    const fs::path fake = dir / "povray", marker = dir / "failed-once", runs = dir / "runs";
    const std::string pov = "'" + real.executable.string() + "'";
    {
        std::ofstream f(fake);
        f << "#!/bin/sh\n"
          << "if [ \"$1\" != --version ] && [ ! -e '" << marker.string() << "' ]; then\n"
          << "  touch '" << marker.string() << "'\n"
          << "  echo 'Failed to start render: Timed out waiting for worker thread startup' >&2\n"
          << "  exit 1\n"
          << "fi\n"
          << "exec " << pov << " \"$@\"\n";
    }
    fs::permissions(fake, fs::perms::owner_all);
    reference::PovrayOptions o = test::test_options();
    o.povray = fake;
    const auto e = exporters::povray::export_scene(test::load_data_scene("povray/clean.json"));
    const reference::PovrayResult r = reference::render_povray(e, o);
    CHECK(fs::exists(marker));  // the first attempt did fail
    CHECK(r.image.width == e.width);

    // Any other failure is reported at once, not retried.
    {
        std::ofstream f(fake);
        f << "#!/bin/sh\n"
          << "if [ \"$1\" = --version ]; then exec " << pov << " --version; fi\n"
          << "echo render >> '" << runs.string() << "'\n"
          << "echo 'Parse Error: broken' >&2\n"
          << "exit 1\n";
    }
    const std::string msg = error_of([&] { reference::render_povray(e, o); });
    CHECK_THAT(msg, Catch::Contains("Parse Error"));
    std::ifstream lines(runs);
    std::string line;
    int count = 0;
    while (std::getline(lines, line)) ++count;
    CHECK(count == 1);
    fs::remove_all(dir);
}

TEST_CASE(
    "povray runner: the scratch HOME holds a strict povray.conf, the child sees no other ini") {
    const reference::ScratchFolder sb("povray");
    std::ifstream f(sb.home() / ".povray" / "3.7" / "povray.conf");
    std::stringstream text;
    text << f.rdbuf();
    CHECK_THAT(text.str(), Catch::Contains("[File I/O Security]\nrestricted"));
    CHECK_THAT(text.str(), Catch::Contains("[Shellout Security]\nforbidden"));
    CHECK_THAT(text.str(), Catch::Contains("read = " + sb.in().string()));
    CHECK_THAT(text.str(), Catch::Contains("read+write = " + sb.out().string()));
    CHECK(fs::is_empty(sb.work()));  // no ./povray.ini where POV-Ray runs
    const auto env = sb.environment();
    CHECK(std::find(env.begin(), env.end(), "HOME=" + sb.home().string()) != env.end());
    CHECK(std::find(env.begin(), env.end(), "POVINI=" + (sb.root() / "povray.ini").string()) !=
          env.end());
}

TEST_CASE("povray fact: 3.7.0.10 ignores [File I/O Security], so the conf alone protects nothing") {
    // Run POV-Ray directly (bypassing the vocabulary check) with the sandbox's
    // strict conf: a write outside the permitted folders still happens. If
    // this ever fails, POV-Ray enforces its conf again; docs/povray.md says why.
    const reference::PovrayInstall pov = test::require_povray();
    const reference::ScratchFolder sb("povray");
    const fs::path escaped = sb.work() / "escaped.txt";
    {
        std::ofstream f(sb.in() / "write.pov");
        f << "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n#fopen F \"" << escaped.string()
          << "\" write\n#write (F, \"x\")\n#fclose F\n"
          << kCamera;
    }
    const reference::ProcessResult r =
        reference::run_process({{pov.executable.string(), "+I" + (sb.in() / "write.pov").string(),
                                 "+O" + (sb.out() / "w.png").string(), "+W8", "+H8", "-D"},
                                sb.environment(),
                                sb.work(),
                                sb.out() / "w.out",
                                sb.out() / "w.err",
                                60});
    INFO(reference::last_lines(r.err, 5));
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(escaped));
}

TEST_CASE("process: the exit code, the captured output and a missing program") {
    const reference::ScratchFolder sb("povray");
    const reference::ProcessResult r =
        reference::run_process({{"/bin/sh", "-c", "echo out; echo err >&2; exit 3"},
                                sb.environment(),
                                sb.work(),
                                sb.out() / "o",
                                sb.out() / "e",
                                10});
    CHECK(r.exit_code == 3);
    CHECK(r.out == "out\n");
    CHECK(r.err == "err\n");
    CHECK_THROWS_AS(reference::run_process(
                        {{"/nonexistent/x"}, {}, sb.work(), sb.out() / "o", sb.out() / "e", 10}),
                    Error);
    CHECK(reference::last_lines("a\r\nb\n\n  c  \n", 2) == "b | c");
}
