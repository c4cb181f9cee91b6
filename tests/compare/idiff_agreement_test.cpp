// `shadecheck compare` with idiff's spellings against Debian's real idiff
// (OpenImageIO 2.4, package openimageio-tools) on the same files: the exit
// codes agree on every case of the table, except the rows idiff 2.4 decides
// without evaluating a test (marked, and documented in docs/compare.md).
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "compare_test_images.h"
#include "tool_support.h"

namespace fs = std::filesystem;
using namespace compare_test;

namespace {

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("idiff-agreement");
    return dir;
}

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

/// A: the textured image. B: A with `count` pixels' G value raised by
/// `delta` (pixels 0, 7, 14, ...): 2.6% of the 384 pixels for count 10.
void write_pair(const std::string& name, int count, float delta) {
    cmp::Image a = textured(24, 16), b = a;
    for (int k = 0; k < count; ++k) b.pixels[std::size_t(k) * 7 * 3 + 1] += delta;
    write_image(scratch() / (name + "-a.exr"), a);
    write_image(scratch() / (name + "-b.exr"), b);
}

int run_idiff(const std::string& pair, const std::string& flags) {
    const auto r = shadecheck::test::run_command(
        fmt::format("idiff {} {} {}", flags, quoted(scratch() / (pair + "-a.exr")),
                    quoted(scratch() / (pair + "-b.exr"))),
        scratch());
    return r.exit_code;
}

shadecheck::test::CommandResult run_shadecheck(const std::string& pair, const std::string& flags) {
    return shadecheck::test::run_program(
        SHADECHECK_BINARY,
        fmt::format("compare {} {} {}", quoted(scratch() / (pair + "-a.exr")),
                    quoted(scratch() / (pair + "-b.exr")), flags),
        scratch());
}

struct Case {
    const char* pair;
    const char* flags;
    int idiff, shadecheck;  ///< the exit codes expected of each
};

std::vector<float> read_pixels(const fs::path& file, int& channels) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    channels = in->spec().nchannels;
    std::vector<float> v(std::size_t(in->spec().image_pixels()) * std::size_t(channels));
    REQUIRE(in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, v.data()));
    return v;
}

}  // namespace

TEST_CASE("idiff agreement: exit codes of idiff 2.4 and shadecheck compare on one table") {
    require_tool("idiff", "openimageio-tools");
    write_pair("same", 0, 0.0f);
    write_pair("few", 10, 0.01f);  // 10 of 384 pixels (2.6%) off by 0.01
    // clang-format off
    const Case cases[] = {
        {"same", "", 0, 0},
        {"few", "", 2, 2},
        {"few", "-fail 1e-3 -failpercent 1", 2, 2},
        {"few", "-fail 1e-3 -failpercent 5", 1, 1},
        {"few", "-fail 1e-3 -failpercent 5 -warn 1e-3 -warnpercent 5", 0, 0},
        {"few", "-fail 1e-3 -failpercent 5 -warn 1e-3 -warnpercent 1", 1, 1},
        {"few", "-fail 1e-3 -failpercent 5 -hardfail 0.005", 2, 2},
        {"few", "-fail 1e-3 -failpercent 5 -hardfail 0.02", 1, 1},
        {"few", "-fail 1e-3 -failpercent 5 -warn 1e-3 -warnpercent 5 -hardwarn 0.005", 1, 1},
        {"few", "-fail 1e-3 -allowfailures 9", 2, 2},
        {"few", "-fail 1e-3 -allowfailures 10 -warn 1e-3 -warnpercent 5", 0, 0},
        {"few", "-fail 1e-3 -failpercent 5 -hardfail 0.005 -allowfailures 10 -warn 1 -warnpercent 5", 0, 0},
        {"few", "-fail 1e-3 -failpercent 1 -allowfailures 10 -warn 1 -warnpercent 5", 0, 0},
        // idiff 2.4 returns PASS whenever no more than -allowfailures (0)
        // pixels exceed -fail, without making the warn or hard-fail tests;
        // shadecheck makes every test.
        {"few", "-fail 0.02", 0, 1},
        {"few", "-fail 1e-3 -allowfailures 10", 0, 1},
        {"few", "-fail 0.02 -warn 1 -hardfail 0.005", 0, 2},
    };
    // clang-format on
    for (const Case& c : cases) {
        const auto sc = run_shadecheck(c.pair, c.flags);
        INFO(c.pair << " " << c.flags << "\n" << sc.out << sc.err);
        CHECK(run_idiff(c.pair, c.flags) == c.idiff);
        CHECK(sc.exit_code == c.shadecheck);
    }
}

TEST_CASE("idiff agreement: -o, -abs, -scale and -od write what idiff writes") {
    require_tool("idiff", "openimageio-tools");
    write_pair("img", 10, 0.01f);
    write_pair("eq", 0, 0.0f);
    for (const char* flags : {"", "-abs", "-scale 10", "-abs -scale 0.5"}) {
        INFO(flags);
        const fs::path ours = scratch() / "ours.exr", theirs = scratch() / "theirs.exr";
        fs::remove(ours), fs::remove(theirs);
        run_idiff("img", fmt::format("-o {} {}", quoted(theirs), flags));
        const auto r = run_shadecheck("img", fmt::format("-o {} {}", quoted(ours), flags));
        INFO(r.out << r.err);
        REQUIRE(fs::exists(theirs));
        REQUIRE(fs::exists(ours));
        int ca = 0, cb = 0;
        const std::vector<float> a = read_pixels(ours, ca), b = read_pixels(theirs, cb);
        REQUIRE(ca == cb);
        REQUIRE(a.size() == b.size());
        double worst = 0, largest = 0;
        for (std::size_t i = 0; i < a.size(); ++i)
            worst = std::max(worst, double(std::abs(a[i] - b[i]))),
            largest = std::max(largest, double(std::abs(b[i])));
        CHECK(worst <= 1e-6 * largest);
        CHECK(largest > 0);
    }
    // -od: identical images write nothing, images that differ write, also
    // when the comparison passes (idiff 2.4 tests max error != 0).
    for (const auto& [pair, flags, written] :
         {std::tuple{"eq", "", false}, std::tuple{"img", "-fail 1 -warn 1", true},
          std::tuple{"img", "", true}}) {
        INFO(pair << " " << flags);
        const fs::path ours = scratch() / "od-ours.exr", theirs = scratch() / "od-theirs.exr";
        fs::remove(ours), fs::remove(theirs);
        run_idiff(pair, fmt::format("-od -o {} {}", quoted(theirs), flags));
        run_shadecheck(pair, fmt::format("-od -o {} {}", quoted(ours), flags));
        CHECK(fs::exists(theirs) == written);
        CHECK(fs::exists(ours) == written);
    }
}
