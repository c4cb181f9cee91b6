#include "scene/atomic_write.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <string>
#include <system_error>

#include "scene/error.h"

namespace shadecheck {

void write_atomically(const std::filesystem::path& target,
                      const std::function<void(const std::filesystem::path& tmp)>& write) {
    namespace fs = std::filesystem;
    static std::atomic<unsigned> counter{0};
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw Error(target.string() + ": cannot write: folder '" + folder.string() +
                    "' does not exist");
    const fs::path tmp = folder / ("." + target.stem().string() + ".tmp" +
                                   std::to_string(::getpid()) + "-" +
                                   std::to_string(counter++) + target.extension().string());
    try {
        write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(target.string() + ": cannot write: " + ec.message());
    }
}

void write_text_atomically(const std::filesystem::path& target, std::string_view text) {
    write_atomically(target, [&](const std::filesystem::path& tmp) {
        std::ofstream f(tmp, std::ios::binary);
        f.write(text.data(), std::streamsize(text.size()));
        f.close();
        if (!f) throw Error(tmp.string() + ": cannot write: disk full or not writable");
    });
}

void create_output_folder(const std::filesystem::path& dir, std::string_view what) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw Error(dir.string() + ": cannot create the " + std::string(what) +
                    " folder: " + ec.message());
}

}  // namespace shadecheck
