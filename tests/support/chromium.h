#pragma once
/// Headless Chromium for the HTML tests: find it, load a page from the file
/// system and return the DOM after its scripts ran. The pages record their
/// own health in attributes of <html> (data-images-loaded, data-errors).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>

namespace shadecheck::test {

/// $SHADECHECK_CHROMIUM, else chromium (Debian), chromium-browser or google-chrome; "" if none.
inline std::string find_chromium() {
    if (const char* env = std::getenv("SHADECHECK_CHROMIUM")) return env;
    for (const char* dir : {"/usr/bin", "/usr/local/bin", "/snap/bin"})
        for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
            if (std::filesystem::exists(std::filesystem::path(dir) / name))
                return (std::filesystem::path(dir) / name).string();
    return "";
}

/// The standard output of a shell command ("" if it could not start).
inline std::string command_output(const std::string& cmd) {
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return "";
    std::string out;
    char buf[4096];
    while (std::size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    pclose(pipe);
    return out;
}

/// The DOM of file://PAGE after `budget_ms` of virtual time, with a fresh
/// profile folder (its stderr.txt keeps Chromium's log); at most 120 s.
inline std::string dump_dom(const std::string& chromium, const std::filesystem::path& page,
                            const std::filesystem::path& profile, int budget_ms) {
    std::filesystem::create_directories(profile);
    return command_output(
        "timeout 120 '" + chromium +
        "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
        "--disable-background-networking --disable-component-update --disable-sync "
        "--virtual-time-budget=" +
        std::to_string(budget_ms) + " --user-data-dir='" + profile.string() +
        "' --dump-dom 'file://" + page.string() + "' 2>'" + (profile / "stderr.txt").string() +
        "'");
}

/// The value of the first NAME="..." in the DOM, or "".
inline std::string attribute(const std::string& dom, const std::string& name) {
    std::smatch m;
    if (std::regex_search(dom, m, std::regex(name + "=\"([^\"]*)\""))) return m[1];
    return "";
}

}  // namespace shadecheck::test
