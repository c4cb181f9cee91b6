// report/index.html and atlas.html of a small validate run in headless
// Chromium: every image loads (renders, error maps, per-term images, the
// charts) and no script or console error; a broken copy must be caught.
// Exit 0 pass, 1 fail, 77 skipped (chromium or POV-Ray missing and
// SHADECHECK_ALLOW_SKIP=1).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "validate/validate.h"

#include "tests/support/chromium.h"

namespace fs = std::filesystem;

namespace {

constexpr int kSkip = 77;

using shadecheck::test::attribute;
using shadecheck::test::find_chromium;
using Json = shadecheck::validate::Json;

std::string dump_dom(const std::string& chromium, const fs::path& page, const fs::path& profile) {
    return shadecheck::test::dump_dom(chromium, page, profile, 10000);
}

/// The page's own health record: all of at least `min_images` images loaded, no errors.
bool healthy(const std::string& dom, const std::string& label, int min_images) {
    const std::string loaded = attribute(dom, "data-images-loaded"),
                      errors = attribute(dom, "data-errors");
    std::smatch m;
    std::string error_text;
    if (std::regex_search(dom, m, std::regex("<pre id=\"errors\">([^<]*)</pre>")))
        error_text = m[1];
    std::cout << label << ": images loaded " << loaded << ", errors " << errors
              << (error_text.empty() ? "" : "\n" + error_text) << "\n";
    const auto slash = loaded.find('/');
    if (slash == std::string::npos || slash == 0) return false;
    const std::string ok = loaded.substr(0, slash), total = loaded.substr(slash + 1);
    return ok == total && std::stoi(total) >= min_images && errors == "0" && error_text.empty();
}

/// The values of `attr` on the comparison rows of the DOM, top to bottom, and
/// whether each row is hidden.
std::vector<std::pair<std::string, bool>> comparison_rows(const std::string& dom) {
    std::vector<std::pair<std::string, bool>> out;
    const std::regex row("<tr class=\"cmp\" data-verdict=\"([A-Z]+)\"( hidden=\"\")?");
    for (auto it = std::sregex_iterator(dom.begin(), dom.end(), row); it != std::sregex_iterator();
         ++it)
        out.emplace_back((*it)[1], (*it)[2].matched);
    return out;
}

bool check(bool holds, const std::string& what) {
    if (!holds) std::cerr << "FAILED: " << what << "\n";
    return holds;
}

/// With SHADECHECK_SCREENSHOTS=DIR, a PNG of `page` as DIR/NAME (how the
/// screenshots in docs/ are made).
void screenshot(const std::string& chromium, const fs::path& page, const std::string& name,
                const fs::path& profile) {
    const char* to = std::getenv("SHADECHECK_SCREENSHOTS");
    if (!to || !*to) return;
    fs::create_directories(profile);
    const std::string cmd = "timeout 120 '" + chromium +
                            "' --headless --no-sandbox --disable-gpu --hide-scrollbars "
                            "--window-size=1200,1100 --user-data-dir='" +
                            profile.string() + "' --screenshot='" + (fs::path(to) / name).string() +
                            "' 'file://" + page.string() + "' >/dev/null 2>&1";
    std::cout << "screenshot " << name << ": " << (std::system(cmd.c_str()) == 0 ? "ok" : "failed")
              << "\n";
}

/// A failing report (native only, one scene, a rasterizer planted 0.02 too
/// bright): laid out and filtered in the browser, every cell a number, the
/// failure first, compare's page of the failing pair healthy, no dead anchor.
bool failing_report(const std::string& chromium, const fs::path& dir) {
    shadecheck::validate::ValidateOptions o;
    o.scenes = {fs::path(SHADECHECK_SCENES) / "shadow-sphere-on-plane.json"};
    o.renderers = {"native"};
    o.out = dir / "failing";
    o.max_height = 32;
    o.chart = o.atlas = false;
    o.native_render = [](const shadecheck::scene::Scene& s,
                         const shadecheck::renderer::RenderOptions& ro) {
        shadecheck::renderer::Render r = shadecheck::renderer::render(s, ro);
        if (ro.method == shadecheck::scene::Method::raster &&
            ro.shadows != shadecheck::scene::ShadowMode::map)
            for (std::size_t p = 0; p < r.object_id.size(); ++p)
                if (r.object_id[p] != 0)
                    for (std::size_t c = 0; c < 3; ++c) r.rgb[3 * p + c] += 0.02f;
        return r;
    };
    const Json results = shadecheck::validate::run_validate(o);
    bool ok = check(shadecheck::validate::exit_code(results) == 2, "the planted fault failed");
    const std::string dom = dump_dom(chromium, o.out / "index.html", dir / "f1");
    ok &= healthy(dom, "failing index.html", 8);
    screenshot(chromium, o.out / "index.html", "validate-report-failing.png", dir / "f4");
    const auto rows = comparison_rows(dom);
    ok &=
        check(rows.size() == 2 && rows[0].first == "FAILURE" && !rows[0].second && !rows[1].second,
              "the failing row first, every row shown");
    ok &= check(attribute(dom, "data-shown") == "2", "the filter shows both rows");
    // Numbers in every metric cell of the compared rows.
    const std::regex cell("<td class=\"n\">([^<]*)</td>");
    std::size_t cells = 0, numbers = 0;
    for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell); it != std::sregex_iterator();
         ++it, ++cells)
        numbers += std::regex_search((*it)[1].str(), std::regex("^[-0-9.e+]+|inf"));
    std::cout << "failing index.html: " << numbers << " of " << cells
              << " metric cells are numbers\n";
    ok &= check(cells == 12 && numbers == cells, "every metric cell holds a number");
    // Filtered by the address: only the failure shown.
    const std::string filtered =
        dump_dom(chromium, fs::path(o.out / "index.html").string() + "#show=FAILURE", dir / "f2");
    const auto frows = comparison_rows(filtered);
    ok &= check(frows.size() == 2 && !frows[0].second && frows[1].second &&
                    attribute(filtered, "data-shown") == "1",
                "#show=FAILURE shows the failure alone");
    // Every in-page link has its target.
    const std::regex link("href=\"#([^\"]+)\"");
    for (auto it = std::sregex_iterator(dom.begin(), dom.end(), link); it != std::sregex_iterator();
         ++it)
        ok &= check(dom.find("id=\"" + (*it)[1].str() + "\"") != std::string::npos,
                    "the anchor #" + (*it)[1].str() + " exists");
    // The matrix and table link compare's page of the pair; it loads cleanly.
    for (const Json& c : results["scenes"][0]["comparisons"])
        if (c["verdict"] == "FAILURE") {
            const std::string viewer = c["maps"]["viewer"].get<std::string>();
            ok &= check(dom.find("href=\"" + viewer + "\"") != std::string::npos,
                        "the page links " + viewer);
            ok &= healthy(dump_dom(chromium, o.out / viewer, dir / "f3"), viewer, 4);
        }
    return ok;
}

bool allowed_to_skip() {
    const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
    return allow && std::string(allow) == "1";
}

}  // namespace

int main() {
    const std::string chromium = find_chromium();
    const bool povray = std::system("povray --version >/dev/null 2>&1") == 0;
    if (chromium.empty() || !povray) {
        const std::string what = chromium.empty() ? "chromium" : "povray";
        if (allowed_to_skip()) {
            std::cout << "SKIPPED: " << what << " not found (SHADECHECK_ALLOW_SKIP=1)\n";
            return kSkip;
        }
        std::cerr << "FAILED: " << what
                  << " not found: install it (make deps), or set SHADECHECK_ALLOW_SKIP=1\n";
        return 1;
    }
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-validate-browser-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    // A small built-in-like suite: two scenes, the chart bases, the real atlas.
    const fs::path suite = dir / "suite";
    fs::create_directories(suite);
    for (const char* n :
         {"shadow-sphere-on-plane", "teapot-gouraud", "tessellated-sphere-phong", "teapot-phong"})
        fs::copy_file(fs::path(SHADECHECK_SCENES) / (std::string(n) + ".json"),
                      suite / (std::string(n) + ".json"));
    fs::create_directory_symlink(fs::path(SHADECHECK_SCENES) / "atlas", suite / "atlas");
    shadecheck::validate::ValidateOptions o;
    o.scenes_dir = suite;
    o.renderers = {"native", "povray"};
    o.out = dir / "report";
    o.cache_dir = dir / "cache";
    o.max_height = 32;
    o.jobs = 2;
    shadecheck::validate::run_validate(o);

    bool ok = true;
    ok &= healthy(dump_dom(chromium, o.out / "index.html", dir / "p1"), "index.html", 40);
    ok &= healthy(dump_dom(chromium, o.out / "atlas.html", dir / "p2"), "atlas.html", 27);
    // Both charts are referenced from index.html (and so counted above).
    std::ifstream in(o.out / "index.html");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string page = ss.str();
    for (const char* svg : {"chart-tessellated-sphere.svg", "chart-teapot.svg"})
        if (page.find(svg) == std::string::npos || !fs::exists(o.out / svg)) {
            std::cerr << "FAILED: " << svg << " missing from the report\n";
            ok = false;
        }
    // Every compared row's metric cells hold numbers (they once all read "–":
    // find_mask returned a pointer into a copy). Rows with three "–" cells in a
    // row may only be comparisons without metrics (skipped or in error).
    const Json results = Json::parse([&] {
        std::ifstream r(o.out / "results.json");
        std::stringstream t;
        t << r.rdbuf();
        return t.str();
    }());
    std::size_t without_metrics = 0;
    for (const Json& sc : results["scenes"])
        for (const Json& c : sc["comparisons"]) without_metrics += !c.contains("metrics");
    const std::regex dashes("<td class=\"n\">–</td><td class=\"n\">–</td><td class=\"n\">–</td>");
    const auto dashed = std::size_t(std::distance(
        std::sregex_iterator(page.begin(), page.end(), dashes), std::sregex_iterator()));
    if (dashed != without_metrics) {
        std::cerr << "FAILED: " << dashed << " comparison rows show no metrics, " << without_metrics
                  << " comparisons have none\n";
        ok = false;
    }
    // Layout: passing scenes are folded, so the page stays short (it was about
    // 4,400 px a scene): at most 1,200 px a scene with the charts' images.
    {
        const std::string dom = dump_dom(chromium, o.out / "index.html", dir / "p5");
        const std::string height = attribute(dom, "data-page-height");
        const std::size_t scenes = results["scenes"].size();
        std::cout << "index.html: " << height << " px tall for " << scenes << " scenes\n";
        if (height.empty() || std::stoul(height) > 1200 * scenes) {
            std::cerr << "FAILED: index.html is " << height << " px tall\n";
            ok = false;
        }
    }
    screenshot(chromium, o.out / "index.html", "validate-report-passing.png", dir / "p6");
    ok &= failing_report(chromium, dir);
    // Negative control: a missing image and a throwing script must both be seen.
    std::string broken = std::regex_replace(page, std::regex("src=\"scenes/[^\"]*povray.png\""),
                                            "src=\"missing.png\"");
    broken = std::regex_replace(broken, std::regex("</body>"),
                                "<script>undefined_function();</script></body>");
    std::ofstream(o.out / "broken.html") << broken;
    const bool broken_ok =
        healthy(dump_dom(chromium, o.out / "broken.html", dir / "p3"), "broken control", 1);
    // A scene file named like markup fails to load and is reported under its
    // stem: in the page it is text, never an element or an attribute.
    {
        const fs::path hostile = dir / "hostile";
        fs::create_directories(hostile);
        const fs::path file = hostile / "x\"><svg onload=alert(1)>.json";
        std::ofstream(file) << "{ not a scene";
        shadecheck::validate::ValidateOptions h = o;
        h.scenes = {file, fs::path(SHADECHECK_SCENES) / "ambient-only.json"};
        h.renderers = {"native"};
        h.out = hostile / "report";
        h.chart = h.atlas = false;
        shadecheck::validate::run_validate(h);
        const std::string dom = dump_dom(chromium, h.out / "index.html", dir / "p4");
        const bool live = dom.find("<svg") != std::string::npos ||
                          dom.find("onload=\"alert") != std::string::npos;
        const bool shown = dom.find("x\"&gt;&lt;svg onload=alert(1)&gt;") != std::string::npos;
        std::cout << "markup-named scene: " << (live ? "live markup" : "no live markup") << ", "
                  << (shown ? "its name shown as text" : "its name not shown") << "\n";
        if (live || !shown) {
            std::cerr << "FAILED: the markup-named scene's stem reached the page as markup, or "
                         "is not shown as text\n";
            ok = false;
        }
        ok &= healthy(dom, "markup-named scene's index.html", 1);
    }
    if (!ok)
        std::cerr << "FAILED: the report did not load cleanly in " << chromium << " (" << dir
                  << ")\n";
    if (broken_ok) std::cerr << "FAILED: the broken control page was not detected\n";
    if (ok && !broken_ok) fs::remove_all(dir);
    return ok && !broken_ok ? 0 : 1;
}
