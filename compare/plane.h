#pragma once
/// One channel of an image as a width x height float grid (row-major), and
/// the separable filtering the perceptual metrics are built on.
#include <algorithm>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace shadecheck::compare {

/// An allocator that leaves new floats uninitialised (no memset of planes that
/// are about to be overwritten: at 2048² that pass is a tenth of a comparison).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitialisedAllocator<U>;
    };
    UninitialisedAllocator() = default;
    template <class U>
    UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (sizeof...(Args) == 0)
            ::new (static_cast<void*>(p)) U;
        else
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

struct Plane {
    int width = 0, height = 0;
    std::vector<float, UninitialisedAllocator<float>> v;

    Plane() = default;
    /// Values uninitialised: the producer writes every one.
    Plane(int w, int h) : width(w), height(h), v(std::size_t(w) * std::size_t(h)) {}
    Plane(int w, int h, float fill) : width(w), height(h), v(std::size_t(w) * std::size_t(h), fill) {}
    float& operator()(int x, int y) { return v[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    float operator()(int x, int y) const { return v[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

/// Correlates every row (horizontal) or column (vertical) with an odd-length
/// kernel centred on the pixel; samples beyond the border repeat the edge
/// pixel (clamp-to-edge, as FLIP does). Parallel over rows with TBB.
Plane filter_rows(const Plane& in, const std::vector<float>& kernel);
Plane filter_columns(const Plane& in, const std::vector<float>& kernel);
/// filter_columns(filter_rows(in, kx), ky).
Plane filter_separable(const Plane& in, const std::vector<float>& kx, const std::vector<float>& ky);

/// Strip processing, for cache locality and bounded memory: the perceptual
/// metrics run their filters on horizontal strips with a halo of rows.
/// Rows [y0 − halo, y1 + halo) of `in`; rows outside the image repeat the edge
/// row, so filtering the strip equals filtering the image (clamp-to-edge).
Plane rows_with_halo(const Plane& in, int y0, int y1, int halo);
/// Calls fn(y0, y1) for strips of `rows` rows covering [0, height), in parallel.
template <typename Fn>
void for_each_strip(int height, int rows, Fn&& fn);
/// Serial filters for use inside a strip. filter_columns_central returns only
/// rows [halo, in.height − halo) (the strip without its halo; halo >= radius).
Plane filter_rows_serial(const Plane& in, const std::vector<float>& kernel);
Plane filter_columns_central(const Plane& in, const std::vector<float>& kernel, int halo);

/// The Gaussian exp(-x²/2σ²) sampled at integer x in [-radius, radius],
/// normalised to sum 1.
std::vector<float> gaussian_kernel(double sigma, int radius);

}  // namespace shadecheck::compare

#include <tbb/parallel_for.h>

template <typename Fn>
void shadecheck::compare::for_each_strip(int height, int rows, Fn&& fn) {
    const int strips = (height + rows - 1) / rows;
    tbb::parallel_for(0, strips, [&](int s) { fn(s * rows, std::min(height, (s + 1) * rows)); });
}
