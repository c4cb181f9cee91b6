#pragma once
/// Pixel regions the metrics are split by. A mask holds one byte per pixel,
/// row-major: 1 = the pixel belongs to the region.
#include <cstdint>
#include <string>
#include <vector>

namespace shadecheck::compare {

struct Mask {
    std::string name;         ///< "all", "interior", "silhouette", "background", "lit", "shadowed"
    std::string description;  ///< one line for reports
    std::vector<std::uint8_t> in;
    std::size_t count() const;
};

/// Splits pixels by an object-id AOV (0 = background, k = object k-1):
/// silhouette = the id changes somewhere in the pixel's 3x3 neighbourhood
/// (neighbours outside the image are ignored); interior = non-zero id and not
/// silhouette; background = zero id and not silhouette. The three are
/// disjoint and cover the image.
std::vector<Mask> masks_from_object_id(const std::vector<float>& id, int width, int height);

/// Splits `interior` by a shadow AOV (> 0.5 = in shadow): "lit", "shadowed".
std::vector<Mask> masks_from_shadow(const std::vector<float>& shadow, const Mask& interior);

/// Pixels within Chebyshev distance n of a set pixel (n = 0: the set itself).
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& in, int width, int height, int n);

/// A user mask image: a pixel is included where its value is > 0.5.
std::vector<std::uint8_t> mask_from_values(const std::vector<float>& values);

/// a AND b, elementwise.
std::vector<std::uint8_t> intersect(const std::vector<std::uint8_t>& a,
                                    const std::vector<std::uint8_t>& b);
/// a AND NOT b, elementwise.
std::vector<std::uint8_t> subtract(const std::vector<std::uint8_t>& a,
                                   const std::vector<std::uint8_t>& b);

}  // namespace shadecheck::compare
