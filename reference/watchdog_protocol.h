#pragma once
/// What shadecheck and its watchdog executable, shadecheck-watchdog
/// (reference/watchdog_main.cpp), say to each other. shadecheck starts it with
/// posix_spawn (no copy of shadecheck's address space), with these file
/// descriptors and no others (0, 1 and 2 are /dev/null):
///
///   shadecheck-watchdog process     the renderer watchdog (reference/process.h)
///     3  the run's spec (a memfd, read from offset 0; format below)
///     4  the renderer's stdout file   5  its stderr file
///     6  ctl: one end of a socket pair (shadecheck writes with MSG_NOSIGNAL);
///        'E' restarts the timeout, any other byte or EOF (shadecheck died)
///        ends the renderer's tree
///     7  status: write end of a pipe; one WatchReport once the tree is gone
///
///   shadecheck-watchdog folder PATH  the scratch folder watchdog
///     3  read end of a pipe; at EOF PATH is removed (reference/scratch_folder.h)
///
/// The spec: a SpecHeader, then 1 + argc + envc strings (the working folder,
/// argv, the environment), each as a std::uint32_t byte count and the bytes
/// (no NUL byte inside; the watchdog adds the terminating one).
#include <cstdint>

namespace shadecheck::reference::watchdog {

inline constexpr const char* kName = "shadecheck-watchdog";

inline constexpr int kSpecFd = 3, kOutFd = 4, kErrFd = 5, kCtlFd = 6, kStatusFd = 7;
inline constexpr int kProcessFds = 8;  ///< descriptors 0 .. kProcessFds − 1 are used
inline constexpr int kFolderPipeFd = 3;

inline constexpr std::uint32_t kMagic = 0x53435744;  // "SCWD"
inline constexpr std::uint32_t kVersion = 1;

struct SpecHeader {
    std::uint32_t magic = kMagic;
    std::uint32_t version = kVersion;
    double timeout_seconds = 0;  ///< 0 or less: no timeout
    std::uint64_t memory_limit_bytes = 0;
    std::uint32_t argc = 0, envc = 0;
};

/// What the watchdog tells shadecheck about the renderer when its tree is gone.
struct WatchReport {
    std::int32_t status = 0;      ///< waitpid status of the renderer
    std::int32_t timed_out = 0;   ///< 1 when the timeout ended it
    std::int32_t exec_errno = 0;  ///< non-zero when the renderer could not be started
    std::int32_t killed = 0;      ///< 1 when shadecheck asked for (or died before) the end
    std::int32_t bad_spec = 0;    ///< 1 when the spec could not be read (nothing ran)
};

}  // namespace shadecheck::reference::watchdog
