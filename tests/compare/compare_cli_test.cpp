// `shadecheck compare` from the outside: every exit code, the reports, the
// strict input contract.
#include <sys/stat.h>

#include <fmt/format.h>
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compare/colour.h"
#include "compare/sha256.h"
#include "compare_test_images.h"

#include "tests/support/command.h"

namespace fs = std::filesystem;
using namespace compare_test;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("compare-cli");
    return dir;
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, "compare " + args, scratch());
}

/// Writes a textured RGB EXR, every value plus `offset`; returns its quoted path.
std::string exr(const std::string& name, float offset = 0.0f, int w = 24, int h = 16) {
    cmp::Image img = textured(w, h);
    for (auto& v : img.pixels) v += offset;
    write_image(scratch() / name, img);
    return fmt::format("'{}'", (scratch() / name).string());
}

std::string path(const std::string& name) {
    return fmt::format("'{}'", (scratch() / name).string());
}

}  // namespace

TEST_CASE("compare cli: identical images exit 0 and print PASS last") {
    const Result r = run(exr("a.exr") + " " + exr("a2.exr"));
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::EndsWith("PASS\n") && Catch::Contains("PSNR inf dB"));
    const Result v = run(exr("a.exr") + " " + exr("a2.exr") + " -v");
    CHECK_THAT(v.out, Catch::EndsWith("PASS\n") && Catch::Contains("PSNR inf dB (peak 1)"));
}

TEST_CASE("compare cli: exit 1 when only a warning threshold is exceeded") {
    const Result r = run(exr("a.exr") + " " + exr("b-warn.exr", 0.01f) + " --fail 0.5 --warn 1e-3");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.out, Catch::EndsWith("WARNING\n"));
}

TEST_CASE("compare cli: exit 2 on failure, with the failing check named") {
    const Result r = run(exr("a.exr") + " " + exr("b-fail.exr", 0.01f) + " --fail 1e-3");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.out, Catch::Contains("FAILURE: all:") && Catch::EndsWith("FAILURE\n"));
}

TEST_CASE("compare cli: exit 3 on a size mismatch, never padding") {
    const Result r = run(exr("a.exr") + " " + exr("small.exr", 0.0f, 24, 8));
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::Contains("size mismatch") && Catch::Contains("24x16") &&
                          Catch::Contains("24x8"));
}

TEST_CASE("compare cli: exit 3 on a channel mismatch (RGB against RGBA)") {
    write_image(scratch() / "rgba.exr", 24, 16, {"R", "G", "B", "A"},
                std::vector<float>(24 * 16 * 4, 0.5f));
    const Result r = run(exr("a.exr") + " " + path("rgba.exr"));
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::Contains("channel mismatch") && Catch::Contains("--channels"));
    CHECK(run(exr("a.exr") + " " + path("rgba.exr") + " --channels R,G,B --fail 1 --warn 1")
              .exit_code == 0);
}

TEST_CASE("compare cli: exit 3 when a mask image has another size") {
    write_image(scratch() / "mask.png", 8, 8, {"Y"}, std::vector<float>(64, 1.0f),
                OIIO::TypeDesc::UINT8);
    const Result r = run(exr("a.exr") + " " + exr("a2.exr") + " --mask " + path("mask.png"));
    CHECK(r.exit_code == 3);
    CHECK_THAT(r.err, Catch::Contains("--mask"));
}

TEST_CASE("compare cli: exit 4 when a file is missing or not an image, with a JUnit error case") {
    std::ofstream(scratch() / "not-an-image.exr") << "hello";
    const Result missing = run(exr("a.exr") + " " + path("missing.exr"));
    CHECK(missing.exit_code == 4);
    CHECK_THAT(missing.err, Catch::Contains("missing.exr") && Catch::Contains("cannot read"));
    const Result bad =
        run(exr("a.exr") + " " + path("not-an-image.exr") + " --junit " + path("err.xml"));
    CHECK(bad.exit_code == 4);
    CHECK_THAT(slurp(scratch() / "err.xml"),
               Catch::Contains("errors=\"1\"") && Catch::Contains("<error"));
}

TEST_CASE(
    "compare cli: an sRGB PNG is decoded to linear light, with a warning that transfers differ") {
    const std::vector<float> code(24 * 16 * 3, 128.0f / 255.0f);
    write_image(scratch() / "srgb.png", 24, 16, {"R", "G", "B"}, code, OIIO::TypeDesc::UINT8,
                "sRGB");
    const std::vector<float> linear(code.size(), cmp::srgb_to_linear(128.0f / 255.0f));
    write_image(scratch() / "linear.exr", 24, 16, {"R", "G", "B"}, linear);
    const Result r = run(path("srgb.png") + " " + path("linear.exr") + " --fail 1e-6");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out,
               Catch::Contains("transfer functions differ") && Catch::Contains("decoded sRGB"));
}

TEST_CASE("compare cli: NaN in B fails and is reported, --allow-nonfinite lets it pass") {
    std::vector<float> px(24 * 16 * 3, 0.5f);
    write_image(scratch() / "flat.exr", 24, 16, {"R", "G", "B"}, px);
    px[7] = std::numeric_limits<float>::quiet_NaN();
    write_image(scratch() / "nan.exr", 24, 16, {"R", "G", "B"}, px);
    const Result r = run(path("flat.exr") + " " + path("nan.exr"));
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.out, Catch::Contains("B has 1 pixels with NaN or Inf"));
    CHECK(run(path("flat.exr") + " " + path("nan.exr") + " --allow-nonfinite").exit_code == 0);
}

TEST_CASE("compare cli: --json holds the verdict and the inputs' SHA-256") {
    const Result r =
        run(exr("a.exr") + " " + exr("b-fail.exr", 0.01f) + " --json " + path("r.json"));
    CHECK(r.exit_code == 2);
    const nlohmann::json j = nlohmann::json::parse(slurp(scratch() / "r.json"));
    CHECK(j["verdict"] == "FAILURE");
    CHECK(j["exit_code"] == 2);
    CHECK(j["inputs"]["a"]["sha256"] == cmp::sha256_file(scratch() / "a.exr"));
    CHECK(j["masks"][0]["max_abs"]["error"].get<double>() ==
          Catch::Detail::Approx(0.01).epsilon(1e-3));
}

TEST_CASE(
    "compare cli: an objectId channel gives per-mask gates, and a silhouette error fails only "
    "there") {
    const SquareScene s = square_scene(32, 32, 0.6f, 0.1f);
    std::vector<float> a, b;
    const auto masks = cmp::masks_from_object_id(s.id, 32, 32);
    for (std::size_t p = 0; p < s.id.size(); ++p) {
        for (int c = 0; c < 3; ++c) {
            a.push_back(s.rgb[p * 3 + std::size_t(c)]);
            b.push_back(s.rgb[p * 3 + std::size_t(c)] + (masks[1].in[p] ? 0.05f : 0.0f));
        }
        a.push_back(s.id[p]);
        b.push_back(s.id[p]);
    }
    write_image(scratch() / "ids-a.exr", 32, 32, {"R", "G", "B", "objectId"}, a);
    write_image(scratch() / "ids-b.exr", 32, 32, {"R", "G", "B", "objectId"}, b);
    const std::string both = path("ids-a.exr") + " " + path("ids-b.exr") + " --fail 1 --warn 1";
    const Result interior = run(both + " --mask-gate interior:fail=1e-5,warn=1e-5");
    INFO(interior.out);
    CHECK(interior.exit_code == 0);
    const Result silhouette = run(both + " --mask-gate silhouette:fail=1e-2,fail-percent=5");
    CHECK(silhouette.exit_code == 2);
    CHECK_THAT(silhouette.out, Catch::Contains("FAILURE: silhouette:"));
    CHECK(run(both + " --mask-gate 'silhouette:bogus=1'").exit_code != 0);
}

TEST_CASE("compare cli: --html and --maps write their files, and --help lists the gates") {
    const Result r = run(exr("a.exr") + " " + exr("b-warn.exr", 0.01f) + " --html " +
                         path("report") + " --maps " + path("maps") + " --fail 1 --warn 1");
    CHECK(r.exit_code == 0);
    for (const char* f : {"report/index.html", "report/a.png", "report/flip.png", "maps/abs.png",
                          "maps/signed.png"})
        CHECK(fs::exists(scratch() / f));
    const Result help = run("--help");
    CHECK(help.exit_code == 0);
    CHECK_THAT(help.out, Catch::Contains("--mask-gate") && Catch::Contains("--hard-fail"));
}

TEST_CASE("compare cli: an image over --max-pixels is refused from its header, naming the flag") {
    const Result r = run(exr("big-a.exr") + " " + exr("big-b.exr") + " --max-pixels 100");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 4);
    CHECK_THAT(r.err, Catch::Contains("24x16 (384 pixels), more than the limit of 100 pixels") &&
                          Catch::Contains("--max-pixels"));
}

TEST_CASE("compare cli: a FIFO or a device as an input is refused at once, never read") {
    const fs::path fifo = scratch() / "input.fifo";
    fs::remove(fifo);
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const Result r = run(exr("f-a.exr") + " " + path("input.fifo"));
    INFO(r.out << r.err);
    CHECK(r.exit_code == 4);
    CHECK_THAT(r.err, Catch::Contains("input.fifo: cannot read the image: it is a FIFO"));
    const Result z = run(exr("z-a.exr") + " /dev/zero");
    INFO(z.out << z.err);
    CHECK(z.exit_code == 4);
    CHECK_THAT(z.err,
               Catch::Contains("/dev/zero: cannot read the image: it is a character device"));
}

TEST_CASE(
    "compare cli: an output that is a device, a FIFO or a link is refused and left as it was") {
    const fs::path fifo = scratch() / "out.fifo";
    fs::remove(fifo);
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const fs::path link = scratch() / "out-link.json";
    fs::remove(link);
    fs::create_symlink(scratch() / "elsewhere.json", link);
    for (const fs::path& target : {fifo, link, fs::path("/dev/null")}) {
        const fs::file_type before = fs::symlink_status(target).type();
        const Result r =
            run(exr("o-a.exr") + " " + exr("o-b.exr") + " --json '" + target.string() + "'");
        INFO(target << r.out << r.err);
        CHECK(r.exit_code == 4);
        CHECK_THAT(r.err, Catch::Contains(target.string() + ": cannot write: it is a"));
        CHECK(fs::symlink_status(target).type() == before);
    }
    CHECK(!fs::exists(scratch() / "elsewhere.json"));
}
