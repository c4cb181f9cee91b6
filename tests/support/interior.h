#pragma once
/// Interior pixels: the pixels whose whole 3×3 neighbourhood lies in the image
/// and shows "the same surface" as the centre, by whatever test the caller
/// gives (the same object id; also the same shadow state, no crease, ...).
/// Away from silhouettes, creases and shadow edges, renderers that agree on
/// the equation must agree closely, so the tests and benchmarks compare there.
/// One definition, used by every test and benchmark that needs the idea.
#include <cstddef>
#include <vector>

namespace shadecheck::test {

/// True when the 3×3 neighbourhood of pixel (i, j) lies in a width × height
/// image and `same(p, q)` holds for the centre p and each neighbour q (row-
/// major pixel indices; q == p is asked too, so `same` may also test p alone).
template <class Same>
bool neighbourhood_agrees(int width, int height, int i, int j, const Same& same) {
    if (i < 1 || j < 1 || i + 1 >= width || j + 1 >= height) return false;
    const std::size_t p = std::size_t(j) * std::size_t(width) + std::size_t(i);
    for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
            const std::size_t q = std::size_t(j + dj) * std::size_t(width) + std::size_t(i + di);
            if (!same(p, q)) return false;
        }
    return true;
}

/// neighbourhood_agrees for every pixel, as a row-major mask.
template <class Same>
std::vector<bool> interior_mask(int width, int height, const Same& same) {
    std::vector<bool> mask(std::size_t(width) * std::size_t(height), false);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i)
            mask[std::size_t(j) * std::size_t(width) + std::size_t(i)] =
                neighbourhood_agrees(width, height, i, j, same);
    return mask;
}

/// The common case: no object edge in the neighbourhood of an id buffer
/// (anything indexable: a vector, a renderer Plane).
template <class Ids>
bool same_object_around(const Ids& ids, int width, int height, int i, int j) {
    return neighbourhood_agrees(width, height, i, j,
                                [&](std::size_t p, std::size_t q) { return ids[p] == ids[q]; });
}

}  // namespace shadecheck::test
