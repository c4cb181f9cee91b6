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

namespace fs = std::filesystem;
using namespace compare_test;

namespace {

constexpr int kSkip = 77;

std::string find_chromium() {
    if (const char* env = std::getenv("SHADECHECK_CHROMIUM")) return env;
    for (const char* dir : {"/usr/bin", "/usr/local/bin", "/snap/bin"})
        for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
            if (fs::exists(fs::path(dir) / name)) return (fs::path(dir) / name).string();
    return "";
}

std::string run(const std::string& cmd) {
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return "";
    std::string out;
    char buf[4096];
    while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    pclose(pipe);
    return out;
}

std::string dump_dom(const std::string& chromium, const fs::path& page, const fs::path& profile) {
    return run("timeout 120 '" + chromium +
               "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
               "--disable-background-networking --disable-component-update --disable-sync "
               "--virtual-time-budget=5000 --user-data-dir='" + profile.string() +
               "' --dump-dom 'file://" + page.string() + "' 2>'" + (profile / "stderr.txt").string() + "'");
}

std::string attribute(const std::string& dom, const std::string& name) {
    std::smatch m;
    if (std::regex_search(dom, m, std::regex(name + "=\"([^\"]*)\""))) return m[1];
    return "";
}

/// Reports the page's own health record; true when all n images loaded and no error was seen.
bool healthy(const std::string& dom, const std::string& label) {
    const std::string loaded = attribute(dom, "data-images-loaded"), errors = attribute(dom, "data-errors");
    std::smatch m;
    std::string error_text;
    if (std::regex_search(dom, m, std::regex("<pre id=\"errors\">([^<]*)</pre>"))) error_text = m[1];
    std::cout << label << ": images loaded " << loaded << ", errors " << errors
              << (error_text.empty() ? "" : "\n" + error_text) << "\n";
    const auto slash = loaded.find('/');
    return slash != std::string::npos && slash > 0 && loaded.substr(0, slash) == loaded.substr(slash + 1) &&
           loaded.substr(0, slash) != "0" && errors == "0" && error_text.empty();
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
    const fs::path dir = fs::temp_directory_path() / ("shadecheck-html-browser-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const cmp::Image a = textured(96, 64), b = textured(96, 64, 1.0, 0.0);
    const cmp::CompareResult r = cmp::compare_images(a, b);
    cmp::write_html(dir / "report", r, a, b, cmp::default_scale(r));
    fs::create_directories(dir / "profile-good");
    const bool good = healthy(dump_dom(chromium, dir / "report" / "index.html", dir / "profile-good"), "report");

    // Negative control: a missing image and a throwing script must both be seen.
    std::ifstream in(dir / "report" / "index.html");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string broken = std::regex_replace(ss.str(), std::regex("src=\"b.png\""), "src=\"missing.png\"");
    broken = std::regex_replace(broken, std::regex("</body>"), "<script>undefined_function();</script></body>");
    std::ofstream(dir / "report" / "broken.html") << broken;
    fs::create_directories(dir / "profile-broken");
    const bool broken_ok = healthy(dump_dom(chromium, dir / "report" / "broken.html", dir / "profile-broken"),
                                   "broken control");
    if (!good) std::cerr << "FAILED: the report did not load cleanly in " << chromium << "\n";
    if (broken_ok) std::cerr << "FAILED: the broken control page was not detected\n";
    if (good && !broken_ok) fs::remove_all(dir);
    return good && !broken_ok ? 0 : 1;
}
