// Copying output folders without following links (files.h).
#include "validate/files.h"

#include <fmt/format.h>

#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/read_file.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

void own_folder(const fs::path& dir) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(dir, ec);
    if (fs::exists(st) && st.type() != fs::file_type::directory)
        throw Error(
            ErrorKind::io,
            fmt::format("{}: expected a folder or nothing, found {}", dir.string(),
                        st.type() == fs::file_type::symlink ? "a symbolic link"
                                                            : describe_file_type(st.type())));
    fs::create_directory(dir);
}

/// The largest file copied (images and reports are far smaller).
static constexpr std::uintmax_t kMaxShardFile = std::uintmax_t(1) << 30;

void copy_tree(const fs::path& from, const fs::path& to, std::vector<std::string>& skipped,
               const std::string& who) {
    std::error_code ec;
    if (fs::symlink_status(from, ec).type() != fs::file_type::directory) {
        if (fs::is_symlink(fs::symlink_status(from, ec)))
            skipped.push_back(
                fmt::format("{}: left out {}: a symbolic link ({} copies regular files only)", who,
                            from.string(), who));
        return;
    }
    own_folder(to);
    // recursive_directory_iterator does not descend into linked folders by default.
    for (auto it = fs::recursive_directory_iterator(from, ec); !ec && it != fs::end(it);
         it.increment(ec)) {
        const fs::file_type type = it->symlink_status(ec).type();
        const fs::path rel = fs::relative(it->path(), from), dest = to / rel;
        if (type == fs::file_type::directory) {
            own_folder(dest);
            continue;
        }
        if (type != fs::file_type::regular) {
            skipped.push_back(fmt::format(
                "{}: left out {}: {} ({} copies regular files only)", who, it->path().string(),
                type == fs::file_type::symlink ? "a symbolic link" : describe_file_type(type),
                who));
            continue;
        }
        const fs::file_status there = fs::symlink_status(dest, ec);
        if (fs::exists(there) && there.type() != fs::file_type::regular)
            throw Error(
                ErrorKind::io,
                fmt::format("{}: expected a regular file or nothing to copy {} onto, found "
                            "{}",
                            dest.string(), it->path().string(), describe_file_type(there.type())));
        // Read through the checked reader, not fs::copy_file: the entry may have
        // been replaced by a link since it was listed (refused on open), and the
        // copy is written under a temporary name and renamed.
        write_text_atomically(
            dest,
            read_regular_file(it->path(), "file to copy", kMaxShardFile,
                              fmt::format("{} copies files up to 1 GiB", who), Links::refuse));
    }
    if (ec)
        throw Error(ErrorKind::io, fmt::format("{}: cannot copy into {}: {}", from.string(),
                                               to.string(), ec.message()));
}

}  // namespace shadecheck::validate
