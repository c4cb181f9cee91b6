#pragma once
/// Display transforms for pictures (report and PNG only; data stays linear).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace shadecheck::renderer {

enum class Display {
    clamp,      ///< min(max(I, 0), 1)
    normalize,  ///< I / max over the image
    log,        ///< log(1 + I) / log(1 + max)
};

std::optional<Display> display_from_string(const std::string& s);
const char* to_string(Display d);

/// The sRGB transfer function (IEC 61966-2-1) of a display value in [0, 1].
double srgb_encode(double linear);

/// Linear RGB (3 floats per pixel) → 8-bit sRGB through a display transform.
/// Non-finite values show as magenta so that they are seen, not hidden.
std::vector<std::uint8_t> to_display_srgb8(std::span<const float> rgb, Display display);

}  // namespace shadecheck::renderer
