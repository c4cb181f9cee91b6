#pragma once
/// The interface between util/image_file.cpp and the OpenImageIO plugin
/// (util/oiio_plugin.cpp, built as the shared library libshadecheck_oiio.so
/// and loaded with dlopen on first use). Both sides are built from this tree
/// by the same compiler, so C++ types cross it; kAbiVersion guards against a
/// stale plugin from another build.
#include <cstddef>
#include <string>

#include "util/image_file.h"

namespace shadecheck::image_file::plugin {

constexpr int kAbiVersion = 2;

struct Api {
    int abi_version;
    /// Opens the file `path`, or `size` bytes at `bytes` when `bytes` is not
    /// null (`path` then names them). Null with `error` set on failure.
    Reader* (*open)(const char* path, const void* bytes, std::size_t size, std::string* error);
    /// Writes `data` to `path` in the format its extension names. False with
    /// `error` set on failure.
    bool (*write)(const char* path, const WriteSpec* spec, const void* data, std::string* error);
};

}  // namespace shadecheck::image_file::plugin

/// The plugin's one exported symbol.
extern "C" const shadecheck::image_file::plugin::Api* shadecheck_oiio_plugin_api();
