#pragma once
/// A scratch folder for one renderer run, ROOT = TMP/shadecheck-TAG-XXXXXX
/// (TAG "povray" or "blender"). It is a place to work, not a security
/// boundary: what confines POV-Ray is the strict povray.conf written into its
/// scratch HOME (docs/povray.md); Blender runs with --factory-startup and a
/// scratch HOME.
///
///   ROOT/home/.povray/3.7/povray.conf   strict: restricted file I/O, no shell-outs,
///                                       reads only from in/, writes only to out/
///   ROOT/povray.ini                     empty; POVINI points here, so neither
///                                       ./povray.ini nor a user's ini is read
///   ROOT/in/   the exported scene       ROOT/out/  images, logs
///   ROOT/work/ the (empty) working folder
///
/// Removed on destruction unless kept; also, unless kept, when shadecheck is
/// interrupted (reference/interrupt.h) and, by a watchdog process
/// (`shadecheck-watchdog folder ROOT`, reference/process.h), when
/// shadecheck dies in any other way (kill -9 included).
#include <filesystem>
#include <string>
#include <vector>

namespace shadecheck::reference {

class ScratchFolder {
  public:
    /// Creates a fresh folder under `parent` (the system temporary folder
    /// when empty). Throws Error if it cannot, if its path holds
    /// characters POV-Ray's option parser would split on, or (unless kept)
    /// when the watchdog executable is not found (locate_watchdog).
    explicit ScratchFolder(const std::string& tag, const std::filesystem::path& parent = {},
                           bool keep = false);
    ~ScratchFolder();
    ScratchFolder(const ScratchFolder&) = delete;
    ScratchFolder& operator=(const ScratchFolder&) = delete;

    const std::filesystem::path& root() const { return m_root; }
    std::filesystem::path in() const { return m_root / "in"; }
    std::filesystem::path out() const { return m_root / "out"; }
    std::filesystem::path work() const { return m_root / "work"; }
    std::filesystem::path home() const { return m_root / "home"; }

    /// The child's whole environment: PATH (system folders only), HOME,
    /// POVINI, LC_ALL=C.
    std::vector<std::string> environment() const;

    /// The povray.conf text written into the scratch HOME.
    std::string povray_conf() const;

  private:
    void release();  ///< removes the folder, ends its watchdog
    std::filesystem::path m_root;
    bool m_keep;
    int m_watchdog_fd = -1;  ///< the write end of the folder watchdog's pipe
    int m_watchdog_pid = -1;
};

}  // namespace shadecheck::reference
