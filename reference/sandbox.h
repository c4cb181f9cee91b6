#pragma once
/// A scratch folder for one POV-Ray run (research/povray.md §8):
///
///   ROOT/home/.povray/3.7/povray.conf   strict: restricted file I/O, no shell-outs,
///                                       reads only from in/, writes only to out/
///   ROOT/povray.ini                     empty; POVINI points here, so neither
///                                       ./povray.ini nor a user's ini is read
///   ROOT/in/   the exported scene       ROOT/out/  images, logs
///   ROOT/work/ the (empty) working folder
///
/// Removed on destruction unless kept; also, unless kept, when shadecheck is
/// interrupted (reference/interrupt.h) and, by a watchdog process, when
/// shadecheck dies in any other way (kill -9 included).
#include <filesystem>
#include <string>
#include <vector>

namespace shadecheck::reference {

class Sandbox {
  public:
    /// Creates a fresh folder under `parent` (the system temporary folder
    /// when empty). Throws Error if it cannot, or if its path holds
    /// characters POV-Ray's option parser would split on.
    explicit Sandbox(const std::filesystem::path& parent = {}, bool keep = false);
    ~Sandbox();
    Sandbox(const Sandbox&) = delete;
    Sandbox& operator=(const Sandbox&) = delete;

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
