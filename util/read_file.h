#pragma once
/// Reading input files that may come from anyone (a scene, an OBJ, a
/// renderer's output, a cache entry). Only regular files are read (a FIFO, a
/// device or a folder is refused, and opening never blocks: O_NONBLOCK, then
/// fstat on the open descriptor), and never more than a stated number of
/// bytes. Files another program wrote into a folder of ours (renderer output,
/// cache entries) are read with Links::refuse: a symbolic link is refused too,
/// checked with lstat before the open and O_NOFOLLOW in it, and the file
/// opened must be the one checked.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace shadecheck {

enum class Links { follow, refuse };

/// The bytes of regular file `path`. `what` names the file in messages ("scene
/// file", "cached image"); `limit_name` says how the limit is raised (a flag or
/// a key), shown when the file is larger than `max_bytes`. Throws Error (kind
/// io, or limit for the size) "PATH: cannot read the WHAT: WHY", WHY being, for
/// example, "it is a FIFO, not a regular file".
std::string read_regular_file(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, std::string_view limit_name = {},
                              Links links = Links::follow);

/// Its last `max_bytes` bytes (all of a smaller file), with the same checks
/// but the size: for logs that may be long.
std::string read_regular_tail(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, Links links = Links::follow);

/// Checks, without reading it, that `path` is a regular file no larger than
/// `max_bytes` (for files another library reads, such as EXR through
/// OpenImageIO). Same errors as read_regular_file. Returns its size.
std::uintmax_t check_regular_file(const std::filesystem::path& path, std::string_view what,
                                  std::uintmax_t max_bytes, std::string_view limit_name = {},
                                  Links links = Links::follow);

/// "a FIFO", "a character device", "a folder", ... for messages.
std::string describe_file_type(std::filesystem::file_type type);

}  // namespace shadecheck
