#pragma once
// Small hand-made images for the compare tests, and writing them to files.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "compare/image.h"
#include "compare/masks.h"
#include "util/error.h"

namespace compare_test {

namespace cmp = shadecheck::compare;

/// A smooth, textured RGB image: sums of sinusoids, values in about [0.1, 0.9].
/// Band-limited, so a sub-pixel shift of it is well defined.
inline float texture(double x, double y, int c) {
    return float(0.5 + 0.12 * std::sin(0.31 * x + 0.7 * c) * std::cos(0.23 * y) +
                 0.1 * std::sin(0.11 * x + 0.17 * y + c) + 0.08 * std::cos(0.53 * y - 0.05 * x));
}

/// texture(), sampled at (x − dx, y − dy): the content moved by (dx, dy).
inline cmp::Image textured(int w, int h, double dx = 0.0, double dy = 0.0) {
    std::vector<float> px;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) px.push_back(texture(x - dx, y - dy, c));
    return cmp::make_image(w, h, {"R", "G", "B"}, px);
}

/// Seeded uniform noise in [lo, hi].
inline cmp::Image noise(int w, int h, unsigned seed, float lo = 0.0f, float hi = 1.0f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<float> px(std::size_t(w) * std::size_t(h) * 3);
    for (auto& v : px) v = u(rng);
    return cmp::make_image(w, h, {"R", "G", "B"}, px);
}

inline cmp::Image constant(int w, int h, float v) {
    return cmp::make_image(w, h, {"R", "G", "B"},
                           std::vector<float>(std::size_t(w) * std::size_t(h) * 3, v));
}

/// Writes float or 8-bit pixels with OIIO (channel names as given).
inline void write_image(const std::filesystem::path& file, int w, int h,
                        const std::vector<std::string>& channels, const std::vector<float>& px,
                        OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT,
                        const std::string& colorspace = "") {
    auto out = OIIO::ImageOutput::create(file.string());
    OIIO::ImageSpec spec(w, h, int(channels.size()), type);
    spec.channelnames = channels;
    if (!colorspace.empty()) spec.attribute("oiio:ColorSpace", colorspace);
    if (!out || !out->open(file.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, px.data()) || !out->close())
        throw std::runtime_error("cannot write test image " + file.string());
}

inline void write_image(const std::filesystem::path& file, const cmp::Image& img) {
    write_image(file, img.width, img.height, img.channels, img.pixels);
}

/// A scene-like image with an objectId AOV: a w/2-wide square object (id 1)
/// of value `inside` on a background of value `outside`.
struct SquareScene {
    int w, h;
    std::vector<float> rgb, id;
};
inline SquareScene square_scene(int w, int h, float inside, float outside) {
    SquareScene s{w, h, {}, {}};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool in = x >= w / 4 && x < 3 * w / 4 && y >= h / 4 && y < 3 * h / 4;
            for (int c = 0; c < 3; ++c) s.rgb.push_back(in ? inside : outside);
            s.id.push_back(in ? 1.0f : 0.0f);
        }
    return s;
}

}  // namespace compare_test
