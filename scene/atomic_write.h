#pragma once
/// Writing output files so that a failure leaves nothing behind: write to a
/// temporary name in the same folder, then rename over the target.
#include <filesystem>
#include <functional>

namespace shadecheck {

/// Calls `write(tmp)` with a temporary path beside `target` that keeps its
/// extension (so format detection by extension still works), then renames it
/// to `target`. If `write` throws or the rename fails, the temporary is
/// removed and the error propagates (as shadecheck::Error for the rename).
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace shadecheck
