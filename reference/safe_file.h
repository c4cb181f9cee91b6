#pragma once
/// Reading a file that someone else wrote (a renderer's output, a cache
/// entry): only a regular file, never through a symbolic link, with a size
/// limit, and opened so that a FIFO or a device cannot block or feed bytes
/// without end (the path is checked with lstat before it is opened, and the
/// open descriptor with fstat after).
#include <cstddef>
#include <filesystem>
#include <string>

namespace shadecheck::reference {

/// The whole file. Throws Error naming the file, `what` it should be, and
/// why it was refused: missing, a FIFO, a device, a folder, a link, or more
/// than `max_bytes` (with both sizes).
std::string read_regular_file(const std::filesystem::path& file, std::size_t max_bytes,
                              const std::string& what);

/// Its last `max_bytes` bytes (all of a smaller file); the same checks but
/// the size.
std::string read_regular_tail(const std::filesystem::path& file, std::size_t max_bytes,
                              const std::string& what);

}  // namespace shadecheck::reference
