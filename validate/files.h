#pragma once
/// Copying output folders without following links: merge joins shards'
/// folders with it, the item store (item_store.h) keeps and restores an
/// item's files with it.
#include <filesystem>
#include <string>
#include <vector>

namespace shadecheck::validate {

/// Makes `dir` a folder of its own: an existing link or file in its place
/// is an error (an output must not be written through a link).
void own_folder(const std::filesystem::path& dir);

/// Copies the regular files under `from` into `to`, keeping their relative
/// paths. Links are never followed nor copied (a shard folder may hold one to
/// /etc/passwd or to a folder outside): each one, and anything else that is not
/// a regular file or a folder, is left out with a warning in `skipped`, which
/// `who` ("merge") begins. A destination that exists and is not a regular
/// file is an error. Each file is written under a temporary name and renamed.
void copy_tree(const std::filesystem::path& from, const std::filesystem::path& to,
               std::vector<std::string>& skipped, const std::string& who);

}  // namespace shadecheck::validate
