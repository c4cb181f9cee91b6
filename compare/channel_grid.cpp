#include "compare/channel_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sys/mman.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <new>

#include "compare/vector_clones.h"

namespace shadecheck::compare {

void* allocate_plane_storage(std::size_t bytes) {
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    void* p = nullptr;
    if (bytes >= kHuge) {
        const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
        p = std::aligned_alloc(kHuge, rounded);
        if (p) ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal changes nothing
    } else {
        p = std::malloc(bytes ? bytes : 1);
    }
    if (!p) throw std::bad_alloc();
    return p;
}

void free_plane_storage(void* p) noexcept {
    std::free(p);
}

// The filters are most of FLIP's and SSIM's time: built for AVX2/FMA as well.

namespace {

/// One row correlated with the kernel; `padded` is scratch of width + 2r.
SHADECHECK_VECTOR_CLONES void filter_row(const float* src, float* dst, int w,
                                         const std::vector<float>& kernel,
                                         std::vector<float>& padded) {
    const int r = int(kernel.size() / 2);
    padded.resize(std::size_t(w + 2 * r));
    for (int i = 0; i < w + 2 * r; ++i) padded[std::size_t(i)] = src[std::clamp(i - r, 0, w - 1)];
    std::fill(dst, dst + w, 0.0f);
    for (int k = 0; k <= 2 * r; ++k) {
        const float wk = kernel[std::size_t(k)];
        const float* p = padded.data() + k;
        for (int x = 0; x < w; ++x) dst[x] += wk * p[x];
    }
}

}  // namespace

ChannelGrid filter_rows(const ChannelGrid& in, const std::vector<float>& kernel) {
    assert(kernel.size() % 2 == 1);
    ChannelGrid out(in.width, in.height);
    const std::size_t w = std::size_t(in.width);
    tbb::parallel_for(tbb::blocked_range<int>(0, in.height),
                      [&](const tbb::blocked_range<int>& rows) {
                          std::vector<float> padded;
                          for (int y = rows.begin(); y < rows.end(); ++y)
                              filter_row(&in.v[std::size_t(y) * w], &out.v[std::size_t(y) * w],
                                         in.width, kernel, padded);
                      });
    return out;
}

ChannelGrid filter_rows_serial(const ChannelGrid& in, const std::vector<float>& kernel) {
    ChannelGrid out(in.width, in.height);
    const std::size_t w = std::size_t(in.width);
    std::vector<float> padded;
    for (int y = 0; y < in.height; ++y)
        filter_row(&in.v[std::size_t(y) * w], &out.v[std::size_t(y) * w], in.width, kernel, padded);
    return out;
}

SHADECHECK_VECTOR_CLONES ChannelGrid filter_columns_central(const ChannelGrid& in,
                                                            const std::vector<float>& kernel,
                                                            int halo) {
    const int r = int(kernel.size() / 2), w = in.width;
    assert(r <= halo);
    ChannelGrid out(in.width, in.height - 2 * halo);
    for (int y = 0; y < out.height; ++y) {
        float* dst = &out.v[std::size_t(y) * std::size_t(w)];
        std::fill(dst, dst + w, 0.0f);
        for (int k = -r; k <= r; ++k) {
            const float wk = kernel[std::size_t(k + r)];
            const float* src = &in.v[std::size_t(y + halo + k) * std::size_t(w)];
            for (int x = 0; x < w; ++x) dst[x] += wk * src[x];
        }
    }
    return out;
}

ChannelGrid rows_with_halo(const ChannelGrid& in, int y0, int y1, int halo) {
    ChannelGrid out(in.width, y1 - y0 + 2 * halo);
    const std::size_t w = std::size_t(in.width);
    for (int y = 0; y < out.height; ++y) {
        const int src = std::clamp(y0 - halo + y, 0, in.height - 1);
        std::copy_n(&in.v[std::size_t(src) * w], w, &out.v[std::size_t(y) * w]);
    }
    return out;
}

ChannelGrid filter_columns(const ChannelGrid& in, const std::vector<float>& kernel) {
    assert(kernel.size() % 2 == 1);
    const int r = int(kernel.size() / 2), w = in.width, h = in.height;
    ChannelGrid out(in.width, in.height);
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y < rows.end(); ++y) {
            float* dst = &out.v[std::size_t(y) * std::size_t(w)];
            std::fill(dst, dst + w, 0.0f);
            for (int k = -r; k <= r; ++k) {
                const float wk = kernel[std::size_t(k + r)];
                const float* src = &in.v[std::size_t(std::clamp(y + k, 0, h - 1)) * std::size_t(w)];
                for (int x = 0; x < w; ++x) dst[x] += wk * src[x];
            }
        }
    });
    return out;
}

ChannelGrid filter_separable(const ChannelGrid& in, const std::vector<float>& kx,
                             const std::vector<float>& ky) {
    return filter_columns(filter_rows(in, kx), ky);
}

std::vector<float> gaussian_kernel(double sigma, int radius) {
    std::vector<float> k(std::size_t(2 * radius + 1));
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) sum += std::exp(-double(i * i) / (2.0 * sigma * sigma));
    for (int i = -radius; i <= radius; ++i)
        k[std::size_t(i + radius)] = float(std::exp(-double(i * i) / (2.0 * sigma * sigma)) / sum);
    return k;
}

}  // namespace shadecheck::compare
