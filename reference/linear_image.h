#pragma once
/// Reference images: linear RGB floats, row 0 at the top, as every shadecheck
/// image (DESIGN.md: linear, scene-referred data everywhere).
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace shadecheck::reference {

struct LinearImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  ///< 3 per pixel

    float at(int i, int j, int c) const {
        return rgb[3 * (std::size_t(j) * std::size_t(width) + std::size_t(i)) + std::size_t(c)];
    }
    float max_value() const;
};

/// Reads the first three channels of any image OpenImageIO can open, as
/// float, without any colour conversion (a 16-bit PNG value v reads as
/// v/65535). Throws Error naming the file.
LinearImage read_linear_rgb(const std::filesystem::path& file);

using Metadata = std::vector<std::pair<std::string, std::string>>;

/// Writes 32-bit float OpenEXR (channels R, G, B) atomically, with string
/// attributes. Throws Error naming the file.
void write_linear_exr(const LinearImage& image, const std::filesystem::path& file,
                      const Metadata& metadata = {});

}  // namespace shadecheck::reference
