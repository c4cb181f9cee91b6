#pragma once
/// What happens when shadecheck is told to stop while a renderer runs.
///
/// - SIGINT, SIGTERM and SIGHUP (once install_signal_handlers() has run): the
///   handler only records the signal and writes a byte to a self-pipe. A
///   runner waiting on a renderer (reference/process.h) sees the pipe, ends
///   the renderer's whole process tree, and calls finish_interrupt(), which
///   removes every scratch folder (reference/scratch_folder.h) and ends shadecheck
///   by the same signal (a shell shows 128 + the signal: 130, 143, 129).
///   With no renderer running the handler ends shadecheck at once by the same
///   signal (the watchdogs below still clean up); a second signal does too.
/// - SIGKILL, or any death: each renderer runs under a watchdog process
///   (a child subreaper, so a grandchild that calls setsid is still its
///   descendant) that ends the tree when shadecheck's end of a pipe closes,
///   and each scratch folder has a watchdog that removes it then.
#include <filesystem>

namespace shadecheck::reference {

/// Installs the handlers for SIGINT, SIGTERM and SIGHUP. Call once, early in
/// main (before threads start).
void install_signal_handlers();

/// The signal received (SIGINT, ...), or 0.
int interrupted_signal();

/// The read end of the self-pipe: readable once a signal was received (the
/// byte is never consumed, so every waiter sees it). −1 before
/// install_signal_handlers().
int interrupt_fd();

/// Counts the runners waiting on a renderer, so that the handler knows
/// whether one will notice the signal. RAII.
class ActiveRun {
  public:
    ActiveRun();
    ~ActiveRun();
    ActiveRun(const ActiveRun&) = delete;
    ActiveRun& operator=(const ActiveRun&) = delete;
};

/// Scratch folders to remove on an interrupt (the ScratchFolder registers itself).
void register_scratch(const std::filesystem::path& folder);
void unregister_scratch(const std::filesystem::path& folder);

/// After a runner has ended its renderer's tree: waits (at most 5 s) for the
/// other runners to end theirs, removes every registered scratch folder,
/// says so on stderr, and ends the process by the signal received.
[[noreturn]] void finish_interrupt();

}  // namespace shadecheck::reference
