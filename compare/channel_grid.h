#pragma once
/// ChannelGrid: one channel of an image as a width x height float grid (row-major), and
/// the separable filtering the perceptual metrics are built on.
#include <algorithm>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace shadecheck::compare {

/// The allocator of planes: new floats are left uninitialised (no memset of
/// planes that are about to be overwritten), and blocks of 2 MiB or more are
/// 2 MiB-aligned and advised as transparent huge pages, so that first touch
/// costs one fault per 2 MiB instead of one per 4 KiB (page faults dominated
/// a 2048² comparison on a VM).
void* allocate_plane_storage(std::size_t bytes);
void free_plane_storage(void* p) noexcept;

template <class T>
struct UninitialisedAllocator {
    using value_type = T;
    UninitialisedAllocator() = default;
    template <class U>
    UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(allocate_plane_storage(n * sizeof(T))); }
    void deallocate(T* p, std::size_t) noexcept { free_plane_storage(p); }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (sizeof...(Args) == 0)
            ::new (static_cast<void*>(p)) U;
        else
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const UninitialisedAllocator<U>&) const noexcept {
        return true;
    }
};

struct ChannelGrid {
    int width = 0, height = 0;
    std::vector<float, UninitialisedAllocator<float>> v;

    ChannelGrid() = default;
    /// Values uninitialised: the producer writes every one.
    ChannelGrid(int w, int h) : width(w), height(h), v(std::size_t(w) * std::size_t(h)) {}
    ChannelGrid(int w, int h, float fill)
        : width(w), height(h), v(std::size_t(w) * std::size_t(h), fill) {}
    float& operator()(int x, int y) {
        return v[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
    float operator()(int x, int y) const {
        return v[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
};

/// Correlates every row (horizontal) or column (vertical) with an odd-length
/// kernel centred on the pixel; samples beyond the border repeat the edge
/// pixel (clamp-to-edge, as FLIP does). Parallel over rows with TBB.
ChannelGrid filter_rows(const ChannelGrid& in, const std::vector<float>& kernel);
ChannelGrid filter_columns(const ChannelGrid& in, const std::vector<float>& kernel);
/// filter_columns(filter_rows(in, kx), ky).
ChannelGrid filter_separable(const ChannelGrid& in, const std::vector<float>& kx,
                             const std::vector<float>& ky);

/// Strip processing, for cache locality and bounded memory: the perceptual
/// metrics run their filters on horizontal strips with a halo of rows.
/// Rows [y0 − halo, y1 + halo) of `in`; rows outside the image repeat the edge
/// row, so filtering the strip equals filtering the image (clamp-to-edge).
ChannelGrid rows_with_halo(const ChannelGrid& in, int y0, int y1, int halo);
/// Calls fn(y0, y1) for strips of `rows` rows covering [0, height), in parallel.
template <typename Fn>
void for_each_strip(int height, int rows, Fn&& fn);
/// Serial filters for use inside a strip. filter_columns_central returns only
/// rows [halo, in.height − halo) (the strip without its halo; halo >= radius).
ChannelGrid filter_rows_serial(const ChannelGrid& in, const std::vector<float>& kernel);
ChannelGrid filter_columns_central(const ChannelGrid& in, const std::vector<float>& kernel,
                                   int halo);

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
