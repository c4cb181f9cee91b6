#include "renderer/display.h"

#include <algorithm>
#include <cmath>

namespace shadecheck::renderer {

std::optional<Display> display_from_string(const std::string& s) {
    if (s == "clamp") return Display::clamp;
    if (s == "normalize") return Display::normalize;
    if (s == "log") return Display::log;
    return std::nullopt;
}

const char* to_string(Display d) {
    switch (d) {
        case Display::clamp:
            return "clamp";
        case Display::normalize:
            return "normalize";
        case Display::log:
            return "log";
    }
    return "?";
}

double srgb_encode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

std::vector<std::uint8_t> to_display_srgb8(std::span<const float> rgb, Display display) {
    float peak = 0;
    for (float v : rgb)
        if (std::isfinite(v)) peak = std::max(peak, v);
    std::vector<std::uint8_t> out(rgb.size());
    for (std::size_t k = 0; k < rgb.size(); k += 3) {
        const bool finite =
            std::isfinite(rgb[k]) && std::isfinite(rgb[k + 1]) && std::isfinite(rgb[k + 2]);
        for (std::size_t c = 0; c < 3; ++c) {
            double v = std::max(0.0f, rgb[k + c]);
            if (display == Display::normalize) v = peak > 0 ? v / peak : 0;
            if (display == Display::log)
                v = peak > 0 ? std::log1p(v) / std::log1p(double(peak)) : 0;
            const double shown = finite ? srgb_encode(v) : (c == 1 ? 0.0 : 1.0);
            out[k + c] = std::uint8_t(std::lround(255.0 * shown));
        }
    }
    return out;
}

}  // namespace shadecheck::renderer
