#include "compare/error_maps.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "compare/colour.h"

namespace shadecheck::compare {

namespace {

constexpr int kBar = 28;  // scale bar height in pixels, under the image

/// A 3x5 bitmap font for numbers (e drawn as E): rows top to bottom, bit 2 = left column.
int glyph_row(char c, int row) {
    static const char* chars = "0123456789.-+e";
    static const int rows[14][5] = {
        {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
        {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
        {0, 0, 0, 0, 2}, {0, 0, 7, 0, 0}, {0, 2, 7, 2, 0}, {7, 4, 7, 4, 7}};
    const char* p = std::strchr(chars, c);
    return p && c ? rows[p - chars][row] : 0;
}

/// Draws `text` at (x, y) with 2x2-pixel dots, clipped to the image.
void draw_text(Rgb8Image& img, int x, int y, const std::string& text) {
    for (char c : text) {
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if (glyph_row(c, row) & (4 >> col))
                    for (int k = 0; k < 4; ++k) {
                        const int px = x + 2 * col + (k & 1), py = y + 2 * row + (k >> 1);
                        if (px >= 0 && py >= 0 && px < img.width && py < img.height)
                            img.set(px, py, 255, 255, 255);
                    }
        x += 8;
    }
}

using Colour = std::function<Rgb8(float t)>;  // t in [0,1] along the bar

Rgb8Image with_bar(int w, int h) {
    Rgb8Image img{w, h + kBar,
                  std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h + kBar) * 3, 0)};
    return img;
}

void draw_bar(Rgb8Image& img, int h, const Colour& colour, const std::string& lo,
              const std::string& hi) {
    for (int x = 0; x < img.width; ++x) {
        const Rgb8 c = colour(img.width > 1 ? float(x) / float(img.width - 1) : 0.0f);
        for (int y = h + 2; y < h + 12; ++y) img.set(x, y, c[0], c[1], c[2]);
    }
    draw_text(img, 1, h + 15, lo);
    draw_text(img, img.width - 1 - 8 * int(hi.size()), h + 15, hi);
}

Rgb8Image map_image(const CompareResult& r, const ChannelGrid& map,
                    const std::function<Rgb8(float)>& colour) {
    Rgb8Image img = with_bar(r.width, r.height);
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            const std::size_t p = std::size_t(y) * std::size_t(r.width) + std::size_t(x);
            const float v = map.v[p];
            Rgb8 c = !r.region[p]        ? Rgb8{128, 128, 128}
                     : !std::isfinite(v) ? Rgb8{0, 255, 0}
                                         : colour(v);
            img.set(x, y, c[0], c[1], c[2]);
        }
    return img;
}

}  // namespace

Rgb8Image preview(const Image& image) {
    Rgb8Image img{image.width, image.height, std::vector<std::uint8_t>(image.pixel_count() * 3)};
    auto index = [&](const char* n) {
        auto it = std::find(image.channels.begin(), image.channels.end(), n);
        return it == image.channels.end() ? 0 : int(it - image.channels.begin());
    };
    const int ch[3] = {index("R"), index("G"), index("B")};
    const std::size_t nc = image.channels.size();
    for (std::size_t p = 0; p < image.pixel_count(); ++p) {
        bool finite = true;
        for (int k = 0; k < 3; ++k)
            finite &= std::isfinite(image.pixels[p * nc + std::size_t(ch[k])]);
        for (int k = 0; k < 3; ++k) {
            const float v = image.pixels[p * nc + std::size_t(ch[k])];
            img.rgb[p * 3 + std::size_t(k)] = finite ? srgb8(v) : (k == 1 ? 255 : 0);
        }
    }
    return img;
}

double default_scale(const CompareResult& r) {
    const double m = r.masks.empty() ? 0.0 : r.masks.front().metrics.max_abs.error;
    return m > 0.0 ? m : 1e-6;
}

Rgb8Image abs_error_image(const CompareResult& r, double scale) {
    const auto colour = [&](float v) { return magma(float(v / scale)); };
    Rgb8Image img = map_image(r, r.abs_error, colour);
    draw_bar(
        img, r.height, [](float t) { return magma(t); }, "0", fmt::format("{:.3g}", scale));
    return img;
}

Rgb8Image signed_error_image(const CompareResult& r, double scale) {
    const auto colour = [&](float v) { return diverging(float(v / scale)); };
    Rgb8Image img = map_image(r, r.signed_error, colour);
    draw_bar(
        img, r.height, [](float t) { return diverging(2.0f * t - 1.0f); },
        fmt::format("-{:.3g}", scale), fmt::format("+{:.3g}", scale));
    return img;
}

Rgb8Image flip_image(const CompareResult& r) {
    if (r.flip.v.empty()) return {};
    Rgb8Image img = map_image(r, r.flip, [](float v) { return magma(v); });
    draw_bar(
        img, r.height, [](float t) { return magma(t); }, "0", "1");
    return img;
}

void write_error_maps(const CompareResult& r, const std::filesystem::path& dir, double scale) {
    write_png(dir / "abs.png", abs_error_image(r, scale));
    write_png(dir / "signed.png", signed_error_image(r, scale));
    if (!r.flip.v.empty()) write_png(dir / "flip.png", flip_image(r));
}

}  // namespace shadecheck::compare
