// JSON, JUnit and error maps, read back as a CI job reads them.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "compare/error_maps.h"
#include "compare/reports.h"
#include "compare/sha256.h"
#include "compare_test_images.h"

using namespace compare_test;
using Catch::Detail::Approx;

TEST_CASE("sha256: the FIPS 180-2 test vectors") {
    CHECK(cmp::sha256_bytes("abc") ==
          "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(cmp::sha256_bytes("") ==
          "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_CASE("json: every metric, the thresholds, the verdict and the exit code") {
    const cmp::Image a = constant(8, 8, 0.5f), b = constant(8, 8, 0.5f);
    cmp::GateSet g;
    g.masks["all"].fail = 0.01;
    const nlohmann::json j = nlohmann::json::parse(cmp::to_json(cmp::compare_images(a, b, {}, g)));
    CHECK(j["schema"] == "shadecheck-compare/1");
    CHECK(j["verdict"] == "PASS");
    CHECK(j["exit_code"] == 0);
    CHECK(j["masks"][0]["name"] == "all");
    CHECK(j["masks"][0]["psnr_db"] == "inf");
    CHECK(j["masks"][0]["mae"].get<double>() == 0.0);
    CHECK(j["masks"][0]["ssim"].get<double>() == Approx(1.0));
    CHECK(j["gates"]["masks"]["all"]["fail"].get<double>() == Approx(0.01));
    CHECK(j["gates"]["masks"]["all"]["hard_fail"] == "inf");
    CHECK(j["options"]["flip"]["ppd"].get<double>() == Approx(67.02));
    CHECK(j["options"]["psnr_peak"].get<double>() == Approx(1.0));
    CHECK(j["diagnostics"]["gain"]["gain"].get<double>() == Approx(1.0));
    CHECK(j["checks"].size() >= 3);
}

TEST_CASE("junit: one file for many comparisons counts failures and errors") {
    const cmp::Image a = constant(8, 8, 0.5f), b = constant(8, 8, 0.9f);
    const std::vector<cmp::JunitCase> cases = {
        cmp::junit_case(cmp::compare_images(a, a), "suite.scene", "same"),
        cmp::junit_case(cmp::compare_images(a, b), "suite.scene", "different <&>"),
        cmp::junit_error_case("suite.scene", "missing", "x.exr: cannot read"),
    };
    const std::string xml = cmp::junit_xml("shadecheck", cases);
    CHECK_THAT(xml, Catch::Contains("tests=\"3\" failures=\"1\" errors=\"1\""));
    CHECK_THAT(xml, Catch::Contains("name=\"different &lt;&amp;&gt;\""));
    CHECK_THAT(xml, Catch::Contains("<failure message="));
    CHECK_THAT(xml, Catch::Contains("<error message=\"x.exr: cannot read\""));
}

TEST_CASE("error maps: a scale bar under the image, magma from black to pale yellow") {
    const cmp::Image a = constant(64, 16, 0.0f);
    cmp::Image b = a;
    b.pixels[0] = 0.5f;
    const cmp::CompareResult r = cmp::compare_images(a, b);
    const cmp::Rgb8Image img = cmp::abs_error_image(r, 0.5);
    CHECK(img.width == 64);
    CHECK(img.height == 16 + 28);
    CHECK(int(img.rgb[0]) > 200);  // pixel (0,0) at full scale: pale yellow
    CHECK(int(img.rgb[3]) < 10);   // pixel (1,0): no error, near black
    const std::size_t bar_left = (std::size_t(16 + 5) * 64) * 3, bar_right = bar_left + 63 * 3;
    CHECK(int(img.rgb[bar_left]) < 10);
    CHECK(int(img.rgb[bar_right]) > 200);
    const cmp::Rgb8Image s = cmp::signed_error_image(r, 0.5);
    CHECK(int(s.rgb[0]) > int(s.rgb[2]));  // B brighter: red
}

TEST_CASE("html: the folder holds the page, both previews, the maps and the JSON") {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / "shadecheck-html-unit";
    std::filesystem::remove_all(dir);
    const cmp::Image a = textured(32, 24), b = textured(32, 24, 1.0, 0.0);
    const cmp::CompareResult r = cmp::compare_images(a, b);
    cmp::write_html(dir, r, a, b, cmp::default_scale(r));
    for (const char* f :
         {"index.html", "a.png", "b.png", "abs.png", "signed.png", "flip.png", "result.json"})
        CHECK(std::filesystem::exists(dir / f));
    std::ifstream in(dir / "index.html");
    std::stringstream ss;
    ss << in.rdbuf();
    CHECK_THAT(ss.str(), Catch::Contains("data-images-loaded") &&
                             Catch::Contains("id=\"errors\"") && Catch::Contains("src=\"a.png\"") &&
                             Catch::Contains("px right of A"));
}
