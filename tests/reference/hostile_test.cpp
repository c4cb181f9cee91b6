// A scene whose name, material keys, MTL material names and OBJ group and
// object names hold quotes, newlines, #declare, #fopen, #include and '}'
// exports to valid SDL that renders the same image as the same scene with
// plain names, and writes no file.
#include <filesystem>

#include "tests/reference/povray_support.h"

using namespace shadecheck;
namespace fs = std::filesystem;

TEST_CASE("povray: hostile strings render the same image as clean ones") {
    fs::remove("/tmp/shadecheck-pwned");
    const scene::Scene hostile = test::load_data_scene("povray/hostile.json");
    const scene::Scene clean = test::load_data_scene("povray/clean.json");
    REQUIRE(hostile.materials.size() == clean.materials.size());
    const reference::PovrayResult h = test::render_pov(hostile);
    const reference::PovrayResult c = test::render_pov(clean);
    REQUIRE(h.image.rgb.size() == c.image.rgb.size());
    double worst = 0;
    for (std::size_t k = 0; k < h.image.rgb.size(); ++k)
        worst = std::max(worst, double(std::abs(h.image.rgb[k] - c.image.rgb[k])));
    CHECK(worst == 0);
    CHECK(c.image.max_value() > 0.1);  // something was rendered
    CHECK_FALSE(fs::exists("/tmp/shadecheck-pwned"));
    // And it agrees with the native renderer like any exact scene.
    const renderer::Render native = test::render_native(hostile);
    const std::vector<bool> shadowed = test::shadow_mask(hostile);
    const test::Agreement a = test::agreement(
        native, h.image, test::interior_mask(native, &shadowed), 2e-5 + h.precision_bound);
    INFO("interior max |error| " << a.max_interior);
    CHECK(a.interior_over == 0);
}

// ---- Hostile renderer output: a stand-in `povray` writes what it likes where
// the image belongs. Each case is an error within seconds, naming the file.

#include <chrono>
#include <cmath>
#include <fstream>

#include "reference/linear_image.h"
#include "tests/support/command.h"
#include "util/escape.h"

namespace {

/// A stand-in POV-Ray: reports 3.7, then runs `action` with $out set to the
/// image path it was asked for (+O), and exits 0 unless the action exits.
struct FakePovray {
    fs::path dir, exe;
    FakePovray(const std::string& tag, const std::string& action) {
        dir =
            fs::temp_directory_path() / ("sc-hostile-pov-" + tag + "-" + std::to_string(getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        exe = dir / "povray";
        std::ofstream(exe)
            << "#!/bin/sh\n"
               "if [ \"$1\" = --version ]; then echo 'POV-Ray 3.7.0.10 (stand-in)'; "
               "exit 0; fi\n"
               "for a in \"$@\"; do case \"$a\" in +O*) out=\"${a#+O}\";; esac; done\n"
            << action << "\nexit 0\n";
        fs::permissions(exe, fs::perms::owner_all);
    }
    ~FakePovray() { fs::remove_all(dir); }
};

exporters::povray::Export tiny_pov_export() {
    exporters::povray::Export e;
    e.name = "tiny";
    e.width = e.height = 8;
    e.pov = "camera { location <0, 0, -5> look_at <0, 0, 0> }\n";
    e.passes = {{0, "the whole scene"}};
    return e;
}

/// The error render_povray gives with `fake`, and how long it took.
std::pair<std::string, double> povray_error(
    const FakePovray& fake, const exporters::povray::Export& e = tiny_pov_export()) {
    reference::PovrayOptions o = test::test_options();
    o.povray = fake.exe;
    o.timeout_seconds = 30;
    const auto start = std::chrono::steady_clock::now();
    std::string msg = "(no error)";
    try {
        reference::render_povray(e, o);
    } catch (const Error& ex) {
        msg = ex.what();
    }
    return {msg, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

fs::path exr_of(const fs::path& dir, const std::string& name, int w, int h, float fill,
                float odd = 0, bool use_odd = false) {
    reference::LinearImage img{w, h, std::vector<float>(3 * std::size_t(w * h), fill)};
    if (use_odd) img.rgb[3 * 5 + 1] = odd;  // pixel (5, 0), channel G
    const fs::path p = dir / name;
    reference::write_linear_exr(img, p);
    return p;
}

}  // namespace

TEST_CASE("povray output: a FIFO where the image belongs is refused at once, never read") {
    const FakePovray fake("fifo", "mkfifo \"$out\"");
    const auto [msg, seconds] = povray_error(fake);
    CHECK_THAT(msg, Catch::Contains("cannot read the image: it is a FIFO, not a regular file"));
    CHECK_THAT(msg, Catch::Contains("pass0-probe.exr"));
    CHECK(seconds < 10);
}

TEST_CASE("povray output: a link to /dev/zero as the image is refused at once, never read") {
    const FakePovray fake("zero", "ln -s /dev/zero \"$out\"");
    const auto [msg, seconds] = povray_error(fake);
    CHECK_THAT(msg, Catch::Contains("it is a symbolic link, not a regular file"));
    CHECK(seconds < 10);
}

TEST_CASE("povray output: an image file larger than its size allows is refused before it is read") {
    const FakePovray fake("huge", "truncate -s 3G \"$out\"");
    const auto [msg, seconds] = povray_error(fake);
    CHECK_THAT(msg, Catch::Contains("more than the limit of"));
    CHECK_THAT(msg, Catch::Contains("3221225472 bytes"));
    CHECK(seconds < 10);
}

TEST_CASE("povray output: a truncated EXR is an error naming the file") {
    const fs::path dir = test::scratch_dir("hostile-pov-data");
    const fs::path good = exr_of(dir, "good.exr", 8, 8, 0.25f);
    const std::uintmax_t half = fs::file_size(good) / 2;
    const FakePovray fake(
        "truncated", "head -c " + std::to_string(half) + " '" + good.string() + "' > \"$out\"");
    const auto [msg, seconds] = povray_error(fake);
    CHECK_THAT(msg, Catch::Contains("pass0-probe.exr"));
    CHECK_THAT(msg, Catch::Contains("cannot read"));
    CHECK(seconds < 10);
}

TEST_CASE("povray output: an image of another size is refused before its pixels are read") {
    const fs::path dir = test::scratch_dir("hostile-pov-data");
    const fs::path small = exr_of(dir, "small.exr", 4, 4, 0.25f);
    const FakePovray fake("size", "cp '" + small.string() + "' \"$out\"");
    CHECK_THAT(povray_error(fake).first, Catch::Contains("expected a 8x8 image, got 4x4"));
}

TEST_CASE("povray output: NaN or a negative value in the probe is an error naming the pixel") {
    const fs::path dir = test::scratch_dir("hostile-pov-data");
    for (const float bad : {std::nanf(""), -0.5f}) {
        INFO(bad);
        const fs::path p = exr_of(dir, "bad.exr", 8, 8, 0.25f, bad, true);
        const FakePovray fake("nan", "cp '" + p.string() + "' \"$out\"");
        const std::string msg = povray_error(fake).first;
        CHECK_THAT(msg, Catch::Contains("expected finite values in [0"));
        CHECK_THAT(msg, Catch::Contains("at pixel (5, 0) channel G"));
    }
}

TEST_CASE("povray output: a NaN image makes `reference povray` exit 1 with a one-line message") {
    const fs::path dir = test::scratch_dir("hostile-pov-cli");
    const fs::path p = exr_of(dir, "nan.exr", 256, 256, 0.25f, std::nanf(""), true);
    const FakePovray fake("nan-cli", "cp '" + p.string() + "' \"$out\"");
    const test::CommandResult r = test::run_program(
        SHADECHECK_BINARY,
        "reference povray '" + std::string(SHADECHECK_SCENES) + "/ambient-only.json' -o '" +
            (dir / "out.exr").string() + "' --povray '" + fake.exe.string() + "' --precision half",
        dir);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("shadecheck: error: "));
    CHECK_THAT(r.err, Catch::Contains("nan at pixel (5, 0) channel G"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_FALSE(fs::exists(dir / "out.exr"));
}

TEST_CASE("povray output: control bytes in POV-Ray's messages are shown escaped, never raw") {
    const FakePovray fake("ctl",
                          "printf 'Parse Error: \\033]0;pwned\\007\\033[2J\\233x\\n' >&2; exit 1");
    const std::string msg = povray_error(fake).first;
    CHECK_THAT(msg, Catch::Contains("Parse Error: \\x1b]0;pwned\\x07\\x1b[2J\\x9bx"));
    CHECK(msg.find('\x1b') == std::string::npos);
    CHECK(msg.find('\x07') == std::string::npos);
}

TEST_CASE("escape_control_bytes: C0, DEL, C1 and invalid UTF-8 become \\xNN, other UTF-8 stays") {
    CHECK(shadecheck::escape_control_bytes("a\tb\nc\x7f") == "a\\x09b\\x0ac\\x7f");
    CHECK(shadecheck::escape_control_bytes("\xc2\x9b"
                                           "1m") == "\\xc2\\x9b1m");  // U+009B, CSI
    CHECK(shadecheck::escape_control_bytes("caf\xc3\xa9 \xe2\x88\x9a") ==
          "caf\xc3\xa9 \xe2\x88\x9a");
    CHECK(shadecheck::escape_control_bytes("\xff\xc3") == "\\xff\\xc3");
    CHECK(shadecheck::escape_control_bytes(std::string("x\0y", 3)) == "x\\x00y");
}

TEST_CASE(
    "povray output: --exposure far below the image's maximum is an error naming the exposure, "
    "never a clipped image") {
    test::require_povray();
    scene::Scene s = scene::load_scene(std::string(SHADECHECK_SCENES) + "/ambient-only.json");
    test::shrink(s, 16);
    reference::PovrayOptions o = test::test_options();
    o.exposure = 0.01;
    std::string msg;
    try {
        reference::render_povray(exporters::povray::export_scene(s), o);
    } catch (const Error& e) {
        msg = e.what();
    }
    CHECK_THAT(msg, Catch::Contains("--exposure 0.01 clips the 16-bit image, and so does "
                                    "k = 0.080"));
    CHECK_THAT(msg, Catch::Contains("give a larger --exposure"));
}

TEST_CASE(
    "povray output: a scene far above a half float's 65504 renders finite within its stated "
    "precision") {
    test::require_povray();
    for (const double ia : {1e5, 1e30}) {
        for (const reference::Precision precision :
             {reference::Precision::png16, reference::Precision::half}) {
            scene::Scene s =
                scene::load_scene(std::string(SHADECHECK_SCENES) + "/ambient-only.json");
            test::shrink(s, 16);
            s.ambient = {ia, ia, ia};
            reference::PovrayOptions o = test::test_options();
            o.precision = precision;
            const reference::PovrayResult r =
                reference::render_povray(exporters::povray::export_scene(s), o);
            // ka = 0.8, Od = (1, 0.5, 0.2): the sphere's red channel is 0.8·Ia.
            const double expected = 0.8 * ia;
            const double got = r.image.max_value();
            const double bound =
                r.precision_relative ? r.precision_bound * expected : r.precision_bound;
            INFO("Ia " << ia << " precision " << int(precision) << " got " << got << " bound "
                       << bound);
            CHECK(std::isfinite(got));
            CHECK(std::abs(got - expected) <=
                  bound + 1e-6 * expected);  // + POV-Ray's float colours
            CHECK(r.precision_bound < (r.precision_relative ? 1e-3 : 1e-5 * expected));
        }
    }
}
