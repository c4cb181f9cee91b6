#pragma once
/// Reference images: linear RGB floats, row 0 at the top, as every shadecheck
/// image (docs/design.md: linear, scene-referred data everywhere).
#include <cstddef>
#include <filesystem>
#include <limits>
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
    /// The largest value; NaN when any value is NaN.
    float max_value() const;
};

/// What a reader expects of an image it did not write itself.
struct ImageExpectation {
    /// The size it must have; 0 × 0: any size up to kMaxSide × kMaxSide.
    int width = 0, height = 0;
    static constexpr int kMaxSide = 8192;  ///< the scene format's largest image side
};

/// The most bytes an image file of `e`'s size may hold: 32-bit float RGBA
/// uncompressed, plus a quarter and 1 MiB for headers, tiles and metadata.
std::size_t max_image_file_bytes(const ImageExpectation& e);

/// Reads the first three channels of any image util/image_file.h reads (EXR,
/// PNG, and through OpenImageIO any other format), as
/// float, without any colour conversion (a 16-bit PNG value v reads as
/// v/65535). Only a regular file of at most max_image_file_bytes(expect) is
/// read (util/read_file.h), and its size is checked before its pixels
/// are. Throws Error naming the file.
LinearImage read_linear_rgb(const std::filesystem::path& file, const ImageExpectation& expect = {});

/// The same from the file's bytes, already read; `name` (its extension picks
/// the format) names it in messages.
LinearImage decode_linear_rgb(const std::string& bytes, const std::filesystem::path& name,
                              const ImageExpectation& expect = {});

/// Throws Error naming `what`, the first pixel (column, row, channel) and its
/// value when a value is not finite or lies outside [lo, hi], and how many
/// such values there are.
void check_pixels(const LinearImage& image, double lo, double hi, const std::string& what);

using Metadata = std::vector<std::pair<std::string, std::string>>;

/// Writes 32-bit float OpenEXR (channels R, G, B) atomically, with string
/// attributes. Throws Error naming the file.
void write_linear_exr(const LinearImage& image, const std::filesystem::path& file,
                      const Metadata& metadata = {});

/// The same with a fourth channel, `objectId` (object index + 1, 0 for the
/// background), as the native renderer names it; `object_id` holds one value
/// per pixel.
void write_linear_exr(const LinearImage& image, const std::vector<float>& object_id,
                      const std::filesystem::path& file, const Metadata& metadata = {});

}  // namespace shadecheck::reference
