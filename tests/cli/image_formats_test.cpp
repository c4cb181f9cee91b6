// The shadecheck command and image formats: it does not link OpenImageIO
// (which costs ~0.3 s of start-up in its ~265 libraries), it still reads and
// writes every other format through the plugin, and output names it cannot
// write get a plain message that says what to do.
#include <catch2/catch.hpp>
#include <filesystem>

#include "tests/support/command.h"

namespace fs = std::filesystem;

namespace {

using Result = shadecheck::test::CommandResult;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("image-formats-test");
    return dir;
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, args, scratch());
}

Result shell(const std::string& command) {
    return shadecheck::test::run_command(command, scratch());
}

std::string scene_path(const std::string& name) {
    return std::string(SHADECHECK_SCENES) + "/" + name;
}

}  // namespace

TEST_CASE("image formats: the shadecheck executable does not link OpenImageIO, even indirectly") {
    const Result needed = shell(std::string("readelf -d '") + SHADECHECK_BINARY + "'");
    REQUIRE(needed.exit_code == 0);  // readelf (binutils) is part of the toolchain
    CHECK_THAT(needed.out, Catch::Contains("(NEEDED)") && Catch::Contains("libOpenEXR"));
    CHECK_THAT(needed.out, !Catch::Contains("OpenImageIO"));
    const Result all = shell(std::string("ldd '") + SHADECHECK_BINARY + "'");
    REQUIRE(all.exit_code == 0);
    CHECK_THAT(all.out, Catch::Contains("libpng16"));
    CHECK_THAT(all.out, !Catch::Contains("OpenImageIO") && !Catch::Contains("libopencv") &&
                            !Catch::Contains("libgdal") && !Catch::Contains("libavcodec"));
}

TEST_CASE("image formats: render and compare through OpenImageIO for TIFF, EXR and PNG natively") {
    const fs::path exr = scratch() / "m.exr", tif = scratch() / "m.tif";
    for (const fs::path& out : {exr, tif}) {
        const Result r =
            run("render '" + scene_path("phong-m11.json") + "' -o '" + out.string() + "'");
        INFO(r.err);
        REQUIRE(r.exit_code == 0);
    }
    // The same render through both writers: compare reads the TIFF through the
    // plugin (which names its 4th channel A) and finds every value the same.
    const Result c = run("compare '" + exr.string() + "' '" + tif.string() + "' --channels R,G,B");
    INFO(c.out << c.err);
    CHECK(c.exit_code == 0);
    CHECK_THAT(c.out, Catch::Contains("PASS"));
}

TEST_CASE("image formats: render -o without an extension says to name the file .exr") {
    const fs::path out = scratch() / "noext";
    const Result r = run("render '" + scene_path("phong-m11.json") + "' -o '" + out.string() + "'");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains(out.string() + ": no file extension") &&
                          Catch::Contains("name the file .exr"));
    CHECK_THAT(r.err, !Catch::Contains(".tmp-"));  // not the hidden temporary name
    CHECK(!fs::exists(out));
}

TEST_CASE("image formats: render -o x.png says a render needs .exr and --png for a picture") {
    const fs::path out = scratch() / "x.png";
    const Result r = run("render '" + scene_path("phong-m11.json") + "' -o '" + out.string() + "'");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("x.png: a render has 8 channels") &&
                          Catch::Contains("write the render to .exr") &&
                          Catch::Contains("--png FILE.png"));
    CHECK(!fs::exists(out));
}
