// The HTML report in headless Chromium: every image loads, no script or
// console errors. A broken copy of the page must be caught (negative control).
// Exit 0 pass, 1 fail, 77 skipped (chromium missing and SHADECHECK_ALLOW_SKIP=1).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "compare/compare.h"
#include "compare/error_maps.h"
#include "compare/reports.h"
#include "compare_test_images.h"

#include "tests/support/chromium.h"

namespace fs = std::filesystem;
using namespace compare_test;

namespace {

constexpr int kSkip = 77;

using shadecheck::test::attribute;
using shadecheck::test::find_chromium;

std::string dump_dom(const std::string& chromium, const fs::path& page, const fs::path& profile) {
    return shadecheck::test::dump_dom(chromium, page, profile, 5000);
}

/// Reports the page's own health record; true when all n images loaded and no error was seen.
bool healthy(const std::string& dom, const std::string& label) {
    const std::string loaded = attribute(dom, "data-images-loaded"),
                      errors = attribute(dom, "data-errors");
    std::smatch m;
    std::string error_text;
    if (std::regex_search(dom, m, std::regex("<pre id=\"errors\">([^<]*)</pre>")))
        error_text = m[1];
    std::cout << label << ": images loaded " << loaded << ", errors " << errors
              << (error_text.empty() ? "" : "\n" + error_text) << "\n";
    const auto slash = loaded.find('/');
    return slash != std::string::npos && slash > 0 &&
           loaded.substr(0, slash) == loaded.substr(slash + 1) && loaded.substr(0, slash) != "0" &&
           errors == "0" && error_text.empty();
}

}  // namespace

int main() {
    const std::string chromium = find_chromium();
    if (chromium.empty()) {
        const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
        if (allow && std::string(allow) == "1") {
            std::cout << "SKIPPED: chromium not found (SHADECHECK_ALLOW_SKIP=1)\n";
            return kSkip;
        }
        std::cerr << "FAILED: chromium not found: install Debian's chromium (make deps), or set "
                     "SHADECHECK_ALLOW_SKIP=1 to skip this test\n";
        return 1;
    }
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-html-browser-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const cmp::Image a = textured(96, 64), b = textured(96, 64, 1.0, 0.0);
    const cmp::CompareResult r = cmp::compare_images(a, b);
    cmp::write_html(dir / "report", r, a, b, cmp::default_scale(r));
    fs::create_directories(dir / "profile-good");
    const bool good =
        healthy(dump_dom(chromium, dir / "report" / "index.html", dir / "profile-good"), "report");

    // Negative control: a missing image and a throwing script must both be seen.
    std::ifstream in(dir / "report" / "index.html");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string broken =
        std::regex_replace(ss.str(), std::regex("src=\"b.png\""), "src=\"missing.png\"");
    broken = std::regex_replace(broken, std::regex("</body>"),
                                "<script>undefined_function();</script></body>");
    std::ofstream(dir / "report" / "broken.html") << broken;
    fs::create_directories(dir / "profile-broken");
    const bool broken_ok =
        healthy(dump_dom(chromium, dir / "report" / "broken.html", dir / "profile-broken"),
                "broken control");
    if (!good) std::cerr << "FAILED: the report did not load cleanly in " << chromium << "\n";
    if (broken_ok) std::cerr << "FAILED: the broken control page was not detected\n";
    if (good && !broken_ok) fs::remove_all(dir);
    return good && !broken_ok ? 0 : 1;
}
