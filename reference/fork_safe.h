#pragma once
/// Helpers for the watchdog (reference/watchdog_main.cpp): system calls and
/// stack buffers only, no allocation, so that they are also safe between
/// fork and exec, and in a process forked from a multi-threaded one.
#include <sys/types.h>

namespace shadecheck::reference::fork_safe {

/// Writes "/proc/<pid>/<tail>" into `buf` (at least 64 bytes plus the tail).
void proc_path(char* buf, pid_t pid, const char* tail);

/// Sends `sig` to every process whose parent is `parent` (scanning /proc);
/// returns how many.
int signal_children_of(pid_t parent, int sig);

/// Sends `sig` to every child of this single-threaded process
/// (/proc/self/task/TID/children, else a scan of /proc); returns how many.
int signal_children(int sig);

/// Removes `path` and everything under it, never following a link; true
/// when nothing is left.
bool remove_tree(const char* path);

}  // namespace shadecheck::reference::fork_safe
