#pragma once
/// Reading input files that may come from anyone. Only regular files are read
/// (a FIFO, a device or a folder is refused, and opening never blocks), and
/// never more than a stated number of bytes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace shadecheck {

/// The bytes of regular file `path`. `what` names the file in messages ("scene
/// file", "MTL file"); `limit_name` says how the limit is raised (a flag or a
/// key), shown when the file is larger than `max_bytes`. Throws Error (kind io
/// or limit) "PATH: cannot read the WHAT: WHY".
std::string read_regular_file(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes, std::string_view limit_name = {});

/// Checks, without reading it, that `path` is a regular file no larger than
/// `max_bytes` (for files another library reads, such as EXR through
/// OpenImageIO). Same errors as read_regular_file. Returns its size.
std::uintmax_t check_regular_file(const std::filesystem::path& path, std::string_view what,
                                  std::uintmax_t max_bytes, std::string_view limit_name = {});

/// "a FIFO", "a character device", "a folder", ... for messages.
std::string describe_file_type(std::filesystem::file_type type);

}  // namespace shadecheck
