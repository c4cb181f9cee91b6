#include "reference/sandbox.h"

#include <stdlib.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "scene/error.h"

namespace shadecheck::reference {

namespace fs = std::filesystem;

namespace {

/// POV-Ray splits command-line options at spaces and reads ';' as a comment.
bool option_safe(const std::string& path) {
    for (char c : path)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '/' || c == '_' || c == '.' || c == '-'))
            return false;
    return true;
}

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream f(p, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw Error(fmt::format("{}: cannot write the sandbox file", p.string()));
}

}  // namespace

Sandbox::Sandbox(const fs::path& parent, bool keep) : m_keep(keep) {
    std::error_code ec;
    const fs::path base = parent.empty() ? fs::temp_directory_path(ec) : fs::absolute(parent, ec);
    if (ec) throw Error(fmt::format("POV-Ray sandbox: no temporary folder: {}", ec.message()));
    std::string tmpl = (base / "shadecheck-povray-XXXXXX").string();
    if (!mkdtemp(tmpl.data()))
        throw Error(fmt::format("{}: cannot create the POV-Ray scratch folder: {}", tmpl,
                                std::strerror(errno)));
    m_root = tmpl;
    if (!option_safe(m_root.string())) {
        fs::remove_all(m_root, ec);
        throw Error(
            fmt::format("{}: expected a scratch folder path of [A-Za-z0-9/_.-] only "
                        "(POV-Ray splits options at spaces); set TMPDIR to such a folder",
                        m_root.string()));
    }
    for (const fs::path& d : {in(), out(), work(), home() / ".povray" / "3.7"})
        fs::create_directories(d);
    write_file(home() / ".povray" / "3.7" / "povray.conf", povray_conf());
    write_file(m_root / "povray.ini", "; shadecheck: every option is on the command line\n");
}

Sandbox::~Sandbox() {
    if (m_keep) return;
    std::error_code ec;
    fs::remove_all(m_root, ec);
}

std::string Sandbox::povray_conf() const {
    // A user conf can only tighten the system one; its [Permitted Paths]
    // replaces the system list (unixoptions.cpp).
    return fmt::format(
        "; shadecheck: one untrusted render, strict I/O\n"
        "[File I/O Security]\nrestricted\n"
        "[Shellout Security]\nforbidden\n"
        "[Permitted Paths]\nread = {}\nread+write = {}\n",
        in().string(), out().string());
}

std::vector<std::string> Sandbox::environment() const {
    return {"PATH=/usr/local/bin:/usr/bin:/bin", "HOME=" + home().string(),
            "POVINI=" + (m_root / "povray.ini").string(), "LC_ALL=C"};
}

}  // namespace shadecheck::reference
