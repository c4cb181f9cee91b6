#pragma once
/// 8-bit sRGB PNGs for reports: previews and error maps.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace shadecheck::compare {

struct Rgb8Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;  ///< row-major, row 0 at the top, 3 bytes a pixel
    void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
        std::uint8_t* p = &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
        p[0] = r, p[1] = g, p[2] = b;
    }
};

/// Encodes in memory, then writes with write_text_atomically (util/): a
/// failure, a full disk included, leaves no partial file. Throws Error{io}.
void write_png(const std::filesystem::path& file, const Rgb8Image& image);

}  // namespace shadecheck::compare
