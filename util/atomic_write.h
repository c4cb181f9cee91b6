#pragma once
/// Writing output files so that a failure leaves nothing behind: write to a
/// temporary name in the same folder, then rename over the target. One
/// temporary naming scheme for every writer: ".STEM.tmp-PID-N.EXT" beside the
/// target (N counts within the process, so threads never collide).
#include <filesystem>
#include <functional>
#include <string_view>

namespace shadecheck {

/// A fresh temporary path beside `target` that keeps its extension (so format
/// detection by extension still works).
std::filesystem::path temporary_beside(const std::filesystem::path& target);

/// Throws Error (io) unless `target` is absent or a regular file: an output
/// never replaces a device, a FIFO, a folder or a symbolic link.
void check_replaceable(const std::filesystem::path& target);

/// Calls `write(tmp)` with temporary_beside(target), then renames it to
/// `target`. If `write` throws or the rename fails, the temporary is removed
/// and the error propagates (as Error, kind io, for the rename). The target is
/// checked with check_replaceable before anything is written.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// write_atomically with `bytes` as the file's content, written with checked
/// POSIX writes and an fsync, so a full disk is an Error naming the file and
/// the system's reason ("No space left on device").
void write_text_atomically(const std::filesystem::path& target, std::string_view bytes);

/// Creates folder `dir` (and its parents) for output; a failure is an Error
/// "DIR: cannot create the WHAT folder: WHY".
void create_output_folder(const std::filesystem::path& dir, std::string_view what);

}  // namespace shadecheck
