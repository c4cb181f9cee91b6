#pragma once
/// "Did you mean" suggestions for misspelt keys, names and commands.
#include <string>
#include <string_view>
#include <vector>

namespace shadecheck {

/// Levenshtein distance (insertions, deletions, substitutions of bytes).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate nearest to `word` (the first of equals); empty if none.
std::string nearest(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace shadecheck
