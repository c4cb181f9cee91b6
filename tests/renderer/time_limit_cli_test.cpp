// `shadecheck render --time-limit S` as a user runs it: a render that takes
// longer fails with exit 1 and a message naming the limit and the flag, and
// leaves no output file; one within its limit writes as usual.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "tests/support/command.h"

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("time-limit-test");
    return dir;
}

shadecheck::test::CommandResult render(const std::string& args) {
    return shadecheck::test::run_program(
        SHADECHECK_BINARY,
        "render '" + std::string(SHADECHECK_SCENES) + "/teapot-phong.json' " + args, scratch());
}

}  // namespace

TEST_CASE(
    "cli: render past its --time-limit exits 1, names the limit and the flag, writes nothing") {
    const fs::path exr = scratch() / "late.exr", png = scratch() / "late.png";
    fs::remove(exr), fs::remove(png);
    const auto r =
        render("-o '" + exr.string() + "' --png '" + png.string() + "' --time-limit 1e-9");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("time limit exceeded") && Catch::Contains("1e-09 s") &&
                          Catch::Contains("--time-limit"));
    CHECK_FALSE(fs::exists(exr));
    CHECK_FALSE(fs::exists(png));
    for (const auto& entry : fs::directory_iterator(scratch()))  // nor a temporary beside them
        CHECK(entry.path().filename().string().find("late") == std::string::npos);
}

TEST_CASE("cli: render within its --time-limit writes the EXR, and a limit <= 0 is a usage error") {
    const fs::path exr = scratch() / "in-time.exr";
    fs::remove(exr);
    const auto ok = render("-q -o '" + exr.string() + "' --time-limit 600");
    CHECK(ok.exit_code == 0);
    CHECK(fs::exists(exr));
    const auto zero = render("-q -o '" + exr.string() + "' --time-limit 0");
    CHECK(zero.exit_code != 0);
    CHECK(zero.exit_code != 1);  // refused by the option parser, before any work
    CHECK_THAT(zero.err, Catch::Contains("--time-limit"));
}
