#include "compare/masks.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "compare/channel_grid.h"

namespace shadecheck::compare {

std::size_t Mask::count() const {
    return std::size_t(std::count(in.begin(), in.end(), std::uint8_t(1)));
}

namespace {

using Ids = std::vector<std::int32_t, UninitialisedAllocator<std::int32_t>>;

bool id_changes_around(const Ids& id, int w, int h, int x, int y) {
    const std::int32_t centre = id[std::size_t(y) * std::size_t(w) + std::size_t(x)];
    for (int yy = std::max(0, y - 1); yy <= std::min(h - 1, y + 1); ++yy)
        for (int xx = std::max(0, x - 1); xx <= std::min(w - 1, x + 1); ++xx)
            if (id[std::size_t(yy) * std::size_t(w) + std::size_t(xx)] != centre) return true;
    return false;
}

}  // namespace

std::vector<Mask> masks_from_object_id(const std::vector<float>& id_values, int width, int height) {
    const std::size_t n = std::size_t(width) * std::size_t(height);
    // Ids are small integers stored as float: compare rounded values. (ChannelGrid
    // storage: not zeroed first, and huge-page advised; see plane.h.)
    Ids id(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t p = r.begin(); p < r.end(); ++p)
                              id[p] = std::int32_t(std::lround(id_values[p]));
                      });
    std::vector<Mask> masks;
    masks.push_back({"interior", "object pixels whose 3x3 neighbourhood has one object id",
                     std::vector<std::uint8_t>(n)});
    masks.push_back({"silhouette",
                     "pixels where the object id changes within the 3x3 neighbourhood",
                     std::vector<std::uint8_t>(n)});
    masks.push_back({"background", "pixels with no object (id 0) away from silhouettes",
                     std::vector<std::uint8_t>(n)});
    Mask &interior = masks[0], &silhouette = masks[1], &background = masks[2];
    tbb::parallel_for(0, height, [&](int y) {
        for (int x = 0; x < width; ++x) {
            const std::size_t p = std::size_t(y) * std::size_t(width) + std::size_t(x);
            if (id_changes_around(id, width, height, x, y))
                silhouette.in[p] = 1;
            else if (id[p] != 0)
                interior.in[p] = 1;
            else
                background.in[p] = 1;
        }
    });
    return masks;
}

std::vector<Mask> masks_from_shadow(const std::vector<float>& shadow, const Mask& interior) {
    Mask lit{"lit", "interior pixels the shadow AOV marks lit", interior.in};
    Mask shadowed{"shadowed", "interior pixels the shadow AOV marks in shadow", interior.in};
    for (std::size_t p = 0; p < shadow.size(); ++p) {
        const bool in_shadow = shadow[p] > 0.5f;
        lit.in[p] = lit.in[p] && !in_shadow;
        shadowed.in[p] = shadowed.in[p] && in_shadow;
    }
    return {lit, shadowed};
}

std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& in, int width, int height,
                                 int n) {
    if (n <= 0) return in;
    // Separable max filter: rows, then columns.
    std::vector<std::uint8_t> rows(in.size()), out(in.size());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            std::uint8_t v = 0;
            for (int k = std::max(0, x - n); k <= std::min(width - 1, x + n) && !v; ++k)
                v = in[std::size_t(y) * std::size_t(width) + std::size_t(k)];
            rows[std::size_t(y) * std::size_t(width) + std::size_t(x)] = v;
        }
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            std::uint8_t v = 0;
            for (int k = std::max(0, y - n); k <= std::min(height - 1, y + n) && !v; ++k)
                v = rows[std::size_t(k) * std::size_t(width) + std::size_t(x)];
            out[std::size_t(y) * std::size_t(width) + std::size_t(x)] = v;
        }
    return out;
}

std::vector<std::uint8_t> mask_from_values(const std::vector<float>& values) {
    std::vector<std::uint8_t> m(values.size());
    for (std::size_t p = 0; p < values.size(); ++p) m[p] = values[p] > 0.5f;
    return m;
}

std::vector<std::uint8_t> intersect(const std::vector<std::uint8_t>& a,
                                    const std::vector<std::uint8_t>& b) {
    std::vector<std::uint8_t> m(a.size());
    for (std::size_t p = 0; p < a.size(); ++p) m[p] = a[p] && b[p];
    return m;
}

std::vector<std::uint8_t> subtract(const std::vector<std::uint8_t>& a,
                                   const std::vector<std::uint8_t>& b) {
    std::vector<std::uint8_t> m(a.size());
    for (std::size_t p = 0; p < a.size(); ++p) m[p] = a[p] && !b[p];
    return m;
}

}  // namespace shadecheck::compare
