#pragma once
/// Writing output files so that a failure leaves nothing behind: write to a
/// temporary name in the same folder, then rename over the target.
#include <filesystem>
#include <functional>
#include <string_view>

namespace shadecheck {

/// Calls `write(tmp)` with a temporary path beside `target` that keeps its
/// extension (so format detection by extension still works), then renames it
/// to `target`. If `write` throws or the rename fails, the temporary is
/// removed and the error propagates (as shadecheck::Error for the rename).
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

/// write_atomically with `text` as the file's bytes; a short write (disk
/// full, not writable) is a shadecheck::Error naming the file.
void write_text_atomically(const std::filesystem::path& target, std::string_view text);

/// Creates folder `dir` (and its parents) for output; a failure is a
/// shadecheck::Error "DIR: cannot create the WHAT folder: WHY".
void create_output_folder(const std::filesystem::path& dir, std::string_view what);

}  // namespace shadecheck
