// `shadecheck compare`'s idiff spellings, difference image, output levels
// and folder mode, from the command line (no other program needed).
#include <sys/stat.h>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "compare/colour.h"
#include "compare/compare.h"
#include "compare_test_images.h"
#include "tests/support/command.h"

namespace fs = std::filesystem;
using namespace compare_test;

namespace {

using Result = shadecheck::test::CommandResult;
using shadecheck::test::slurp;

fs::path scratch() {
    static const fs::path dir = shadecheck::test::scratch_dir("compare-modes");
    return dir;
}

std::string q(const fs::path& p) {
    return "'" + p.string() + "'";
}

Result run(const std::string& args) {
    return shadecheck::test::run_program(SHADECHECK_BINARY, "compare " + args, scratch());
}

/// A textured pair, B with `count` pixels' G raised by `delta`; returns "A B".
std::string pair(const std::string& name, int count, float delta) {
    cmp::Image a = textured(24, 16), b = a;
    for (int k = 0; k < count; ++k) b.pixels[std::size_t(k) * 7 * 3 + 1] += delta;
    write_image(scratch() / (name + "-a.exr"), a);
    write_image(scratch() / (name + "-b.exr"), b);
    return q(scratch() / (name + "-a.exr")) + " " + q(scratch() / (name + "-b.exr"));
}

std::vector<float> pixels_of(const fs::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    std::vector<float> v(std::size_t(in->spec().image_pixels()) *
                         std::size_t(in->spec().nchannels));
    REQUIRE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, v.data()));
    return v;
}

std::size_t lines(const std::string& s) {
    return std::size_t(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST_CASE(
    "compare modes: idiff's -fail 1e-3 -failpercent 1 is parsed as --fail and --fail-percent") {
    const std::string ab = pair("few", 10, 0.01f);  // 2.6% of the pixels off by 0.01
    const Result r = run(ab + " -fail 1e-3 -failpercent 1 --json " + q(scratch() / "g.json"));
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    const auto j = nlohmann::json::parse(slurp(scratch() / "g.json"));
    CHECK(j["gates"]["masks"]["all"]["fail"] == 1e-3);
    CHECK(j["gates"]["masks"]["all"]["fail_percent"] == 1.0);
    // Every spelling reaches its option: these pass only if each one was read.
    CHECK(run(ab + " -fail 1e-3 -failpercent 5 -warn 1e-3 -warnpercent 5").exit_code == 0);
    CHECK(run(ab + " -fail 1e-3 -failpercent 5 -warn 1 -hardfail 0.005").exit_code == 2);
    CHECK(run(ab + " -fail 1 -warn 1e-3 -warnpercent 5 -hardwarn 0.005").exit_code == 1);
    CHECK(run(ab + " -fail 1e-3 -warn 1 -allowfailures 10").exit_code == 0);
    CHECK(run(ab + " -fail 1e-3 -warn 1 -allowfailures 9").exit_code == 2);
}

TEST_CASE("compare modes: --allow-failures overrides fail and hard-fail, never the warn tests") {
    const std::string ab = pair("allow", 10, 0.01f);
    CHECK(run(ab + " --fail 1e-3 --hard-fail 0.005 --warn 1 --allow-failures 10").exit_code == 0);
    CHECK(run(ab + " --fail 1e-3 --warn 1e-3 --allow-failures 10").exit_code == 1);
    CHECK(run(ab + " --fail 1e-3 --allow-failures 2.5").exit_code >= 100);  // not a whole number
    CHECK(run(ab + " --mask-gate all:allow-failures=10 --fail 1e-3 --warn 1").exit_code == 0);
}

TEST_CASE("compare modes: idiff's -failrelative is refused, saying how it differs") {
    const Result r = run(pair("rel", 0, 0) + " -failrelative 0.1");
    CHECK(r.exit_code >= 100);
    CHECK_THAT(r.err, Catch::Contains("mean of |A| and |B|") && Catch::Contains("--fail-relative"));
}

TEST_CASE("compare modes: idiff's -p is refused, naming FLIP as the perceptual gate") {
    const Result r = run(pair("yee", 0, 0) + " -p");
    CHECK(r.exit_code >= 100);
    CHECK_THAT(r.err, Catch::Contains("Yee") && Catch::Contains("--fail-flip"));
}

TEST_CASE("compare modes: -o writes A-B, -abs |A-B|, -scale multiplies, -od only if it differs") {
    const std::string ab = pair("diff", 10, 0.01f);
    const fs::path d = scratch() / "d.exr";
    REQUIRE(run(ab + " -o " + q(d)).exit_code == 2);
    const std::vector<float> signed_d = pixels_of(d);
    REQUIRE(signed_d.size() == 24 * 16 * 3);
    CHECK(signed_d[1] == Approx(-0.01f).epsilon(1e-3));  // A − B: B is brighter
    CHECK(signed_d[0] == 0.0f);
    REQUIRE(run(ab + " -o " + q(d) + " -abs -scale 10").exit_code == 2);
    CHECK(pixels_of(d)[1] == Approx(0.1f).epsilon(1e-3));
    const fs::path same = scratch() / "same.exr";
    fs::remove(same);
    CHECK(run(pair("eq", 0, 0) + " -od -o " + q(same)).exit_code == 0);
    CHECK(!fs::exists(same));
    const fs::path png = scratch() / "d.png";
    CHECK(run(ab + " -o " + q(png) + " -abs -scale 50").exit_code == 2);
    CHECK(fs::exists(png));
}

TEST_CASE("compare modes: a difference image without a known extension is refused plainly") {
    const std::string ab = pair("ext", 10, 0.01f);
    for (const char* name : {"nodot", "x.unknownformat"}) {
        const Result r = run(ab + " -o " + q(scratch() / name));
        INFO(r.err);
        CHECK(r.exit_code == 4);
        CHECK_THAT(r.err, Catch::Contains("cannot write the difference image (-o)") &&
                              Catch::Contains(".exr") && !Catch::Contains(".tmp-"));
        CHECK(!fs::exists(scratch() / name));
    }
}

TEST_CASE("compare modes: the default output is short, -v is the full one, -q the verdict") {
    const std::string ab = pair("out", 10, 0.01f);
    const Result brief = run(ab + " -fail 1e-3");
    INFO(brief.out);
    CHECK(lines(brief.out) <= 8);
    CHECK_THAT(brief.out, Catch::StartsWith("Comparing ") &&
                              Catch::Contains("max error 0.00999999") && Catch::Contains("@ (") &&
                              Catch::Contains("10 pixels (2.6%) over 0.001 (fail)") &&
                              Catch::EndsWith("FAILURE\n"));
    const Result full = run(ab + " -fail 1e-3 -v");
    CHECK(lines(full.out) > lines(brief.out) + 4);
    CHECK_THAT(full.out, Catch::Contains("sha256") && Catch::Contains("weighted median"));
    const Result quiet = run(ab + " -fail 1e-3 -q");
    CHECK(quiet.out == "FAILURE\n");
}

TEST_CASE(
    "compare modes: folder mode pairs by path, and missing, extra, failing and odd entries fail") {
    const fs::path a = scratch() / "golden", b = scratch() / "new", out = scratch() / "report";
    fs::remove_all(a), fs::remove_all(b), fs::remove_all(out);
    fs::create_directories(a / "sub"), fs::create_directories(b / "sub");
    const cmp::Image img = textured(24, 16);
    cmp::Image off = img;
    off.pixels[4] += 0.5f;
    for (const fs::path& dir : {a, b}) {
        write_image(dir / "same.exr", img);
        write_image(dir / "sub" / "nested.exr", img);
    }
    write_image(a / "sub" / "fails.exr", img);
    write_image(b / "sub" / "fails.exr", off);
    write_image(a / "only-in-a.exr", img);
    write_image(b / "only-in-b.exr", img);
    write_image(a / "linked.exr", img);
    fs::create_symlink(a / "linked.exr", b / "linked.exr");
    std::ofstream(a / "notes.txt") << "not an image";
    const Result r = run(q(a) + " " + q(b) + " --out " + q(out));
    INFO(r.out << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.out,
               Catch::Contains("PASS     same.exr") && Catch::Contains("PASS     sub/nested.exr") &&
                   Catch::Contains("FAILURE  sub/fails.exr") &&
                   Catch::Contains("MISSING  only-in-a.exr") &&
                   Catch::Contains("EXTRA    only-in-b.exr") &&
                   Catch::Contains("FAILURE  linked.exr: ") && Catch::Contains("symbolic link") &&
                   !Catch::Contains("notes.txt") && Catch::EndsWith("FAILURE\n"));
    const auto j = nlohmann::json::parse(slurp(out / "results.json"));
    CHECK(j["exit_code"] == 2);
    CHECK(j["pairs"].size() == 6);
    const std::string junit = slurp(out / "junit.xml");
    CHECK_THAT(junit, Catch::Contains("tests=\"6\"") && Catch::Contains("failures=\"4\""));
    CHECK(fs::exists(out / "index.html"));
    CHECK(fs::exists(out / "pairs" / "sub" / "fails.exr" / "index.html"));
    // Only the passing pairs: exit 0, like one passing pair.
    fs::remove_all(b / "sub" / "fails.exr");
    fs::remove(a / "sub" / "fails.exr"), fs::remove(a / "only-in-a.exr"),
        fs::remove(b / "only-in-b.exr"), fs::remove(b / "linked.exr"), fs::remove(a / "linked.exr");
    const Result ok = run(q(a) + " " + q(b));
    INFO(ok.out << ok.err);
    CHECK(ok.exit_code == 0);
    CHECK_THAT(ok.out,
               Catch::EndsWith("2 pairs: 2 passed, 0 warned, 0 failed, 0 not compared\nPASS\n"));
}

TEST_CASE(
    "compare modes: folder mode exits 4 when a pair cannot be read, with the gates of a pair") {
    const fs::path a = scratch() / "ga", b = scratch() / "gb";
    fs::remove_all(a), fs::remove_all(b);
    fs::create_directories(a), fs::create_directories(b);
    write_image(a / "x.exr", textured(24, 16));
    cmp::Image off = textured(24, 16);
    off.pixels[4] += 0.01f;
    write_image(b / "x.exr", off);
    CHECK(run(q(a) + " " + q(b)).exit_code == 2);
    CHECK(run(q(a) + " " + q(b) + " --fail 0.1 --warn 0.1").exit_code == 0);
    CHECK(run(q(a) + " " + q(b) + " --fail 0.1").exit_code == 1);
    std::ofstream(b / "y.exr") << "garbage";
    std::ofstream(a / "y.exr") << "garbage";
    const Result r = run(q(a) + " " + q(b) + " --fail 0.1 --warn 0.1");
    INFO(r.out);
    CHECK(r.exit_code == 4);
    CHECK(run(q(a) + " " + q(b) + " --json " + q(scratch() / "x.json")).exit_code == 4);
}

namespace {

/// NVIDIA's definition (FLIP tool, pooling.h getPercentile(p, true)), on the
/// values themselves: sorted ascending, the first whose running sum exceeds p·Σ.
double nvidia_weighted_percentile(std::vector<float> v, double p) {
    std::sort(v.begin(), v.end());
    double total = 0, running = 0;
    for (const float x : v) total += x;
    for (const float x : v)
        if ((running += x) > p * total) return x;
    return 0;
}

}  // namespace

TEST_CASE("compare modes: FLIP's weighted median and quartiles are NVIDIA's") {
    const cmp::Image a = textured(64, 48);
    cmp::Image b = a;
    const cmp::Image n = noise(64, 48, 7, -0.08f, 0.08f);
    for (std::size_t i = 0; i < b.pixels.size(); ++i)
        b.pixels[i] += (i % 5 == 0 ? 4.0f : 0.3f) * n.pixels[i];
    const cmp::CompareResult r = cmp::compare_images(a, b);
    const cmp::MaskResult* all = cmp::find_mask(r, "all");
    REQUIRE(all);
    REQUIRE(all->flip_weighted_median);
    const std::vector<float> map(r.flip.v.begin(), r.flip.v.end());
    const double q1 = nvidia_weighted_percentile(map, 0.25),
                 med = nvidia_weighted_percentile(map, 0.5),
                 q3 = nvidia_weighted_percentile(map, 0.75);
    INFO(q1 << " " << med << " " << q3);
    CHECK(q1 < med);
    CHECK(med < q3);
    CHECK(std::abs(*all->flip_weighted_q1 - q1) <= 1e-4);
    CHECK(std::abs(*all->flip_weighted_median - med) <= 1e-4);
    CHECK(std::abs(*all->flip_weighted_q3 - q3) <= 1e-4);
    // Weighted by value, the median lies above the plain median.
    std::vector<float> sorted = map;
    std::sort(sorted.begin(), sorted.end());
    CHECK(*all->flip_weighted_median > sorted[sorted.size() / 2]);
    const cmp::CompareResult same = cmp::compare_images(a, a);
    CHECK(*cmp::find_mask(same, "all")->flip_weighted_median == 0.0);
}

TEST_CASE("compare modes: HDR-FLIP takes NVIDIA's exposure range and the max over it") {
    // Luminance 4 at one pixel, 0.25 at half the pixels and above: the range
    // is log2(x85 / 4) to log2(x85 / 0.25), x85 the value ACES takes to 0.85.
    std::vector<float> px;
    for (int p = 0; p < 32 * 24; ++p) {
        const float v = p == 5 ? 4.0f : p % 2 ? 0.25f : 0.5f;
        for (int c = 0; c < 3; ++c) px.push_back(v + 0.01f * float((p * 7 + c) % 13));
    }
    const cmp::Image a = cmp::make_image(32, 24, {"R", "G", "B"}, px);
    cmp::Image b = a;
    for (std::size_t i = 0; i < b.pixels.size(); i += 5) b.pixels[i] *= 1.3f;
    const double t = 0.85, qa = 0.36 * (2.51 - t * 2.43), qb = 0.6 * (0.03 - t * 0.59),
                 qc = -t * 0.14;
    const double x85 = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    CHECK(cmp::aces_curve(float(x85)) == Approx(0.85).epsilon(1e-5));
    std::vector<float> lum;
    for (std::size_t p = 0; p < a.pixel_count(); ++p)
        lum.push_back(cmp::luminance(a.pixels[3 * p], a.pixels[3 * p + 1], a.pixels[3 * p + 2]));
    std::vector<float> sorted = lum;
    std::sort(sorted.begin(), sorted.end());
    const cmp::HdrFlipRange range = cmp::hdr_flip_range(a);
    CHECK(range.start == Approx(std::log2(x85 / sorted.back())).epsilon(1e-5));
    CHECK(range.stop == Approx(std::log2(x85 / sorted[sorted.size() / 2])).epsilon(1e-5));
    CHECK(range.count == int(std::max(2.0, std::ceil(range.stop - range.start))));
    cmp::CompareOptions o;
    o.hdr_flip = true;
    const cmp::CompareResult hdr = cmp::compare_images(a, b, o);
    REQUIRE(hdr.hdr_flip);
    // The map is the max of the fixed-exposure maps at those exposures.
    std::vector<float> expected(hdr.flip.v.size(), 0.0f);
    for (int i = 0; i < range.count; ++i) {
        cmp::CompareOptions fixed;
        fixed.flip_exposure = range.start + i * (range.stop - range.start) / (range.count - 1);
        const cmp::CompareResult r = cmp::compare_images(a, b, fixed);
        for (std::size_t p = 0; p < expected.size(); ++p)
            expected[p] = std::max(expected[p], r.flip.v[p]);
    }
    for (std::size_t p = 0; p < expected.size(); ++p) REQUIRE(hdr.flip.v[p] == expected[p]);
    CHECK_THAT(hdr.flip_input, Catch::Contains("HDR-FLIP"));
    // A reference black at more than half its pixels: the nonzero median, said so.
    cmp::Image dark = a;
    for (std::size_t i = 0; i < dark.pixels.size() * 3 / 5; ++i) dark.pixels[i] = 0.0f;
    const cmp::HdrFlipRange d = cmp::hdr_flip_range(dark);
    CHECK(std::isfinite(d.stop));
    CHECK_THAT(d.note, Catch::Contains("median luminance is 0"));
    CHECK_THROWS_AS(cmp::hdr_flip_range(constant(8, 8, 0.0f)), shadecheck::Error);
}

TEST_CASE("compare modes: idiff's -a is honoured for one subimage and refused for more") {
    const std::string ab = pair("all", 0, 0);
    CHECK(run(ab + " -a").exit_code == 0);
    const fs::path multi = scratch() / "multi.tif";
    const cmp::Image img = textured(24, 16);
    OIIO::ImageSpec spec(24, 16, 3, OIIO::TypeDesc::FLOAT);
    const OIIO::ImageSpec specs[2] = {spec, spec};
    auto out = OIIO::ImageOutput::create(multi.string());
    REQUIRE(out);
    REQUIRE(out->supports("multiimage"));
    REQUIRE(out->open(multi.string(), 2, specs));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data()));
    REQUIRE(out->open(multi.string(), spec, OIIO::ImageOutput::AppendSubimage));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data()));
    REQUIRE(out->close());
    const Result r = run(q(multi) + " " + q(multi) + " -a");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 4);
    CHECK_THAT(r.err, Catch::Contains("-a: the file has 2 subimages"));
    CHECK(run(q(multi) + " " + q(multi)).exit_code == 0);  // without -a: the first subimage
}
