#include "compare/colour.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace shadecheck::compare {

float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

namespace {

std::uint8_t srgb8_formula(float v) {
    return std::uint8_t(std::lround(255.0f * linear_to_srgb(v)));
}

/// steps[q] (q = 1..255): the least float in [0, 1] whose code is q or more.
struct Srgb8Steps {
    std::array<float, 256> steps{};
    Srgb8Steps() {
        std::uint32_t lo = 0;  // the bits of 0.0f: every code below is below lo's
        for (int q = 1; q < 256; ++q) {
            std::uint32_t hi = 0x3f800000u;  // 1.0f, whose code is 255
            while (lo < hi) {                // positive floats order as their bits do
                const std::uint32_t mid = lo + (hi - lo) / 2;
                float v;
                std::memcpy(&v, &mid, sizeof v);
                if (srgb8_formula(v) >= q)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            std::memcpy(&steps[std::size_t(q)], &lo, sizeof(float));
        }
    }
};

}  // namespace

std::uint8_t srgb8(float v) {
    static const Srgb8Steps table;
    const auto& s = table.steps;
    return std::uint8_t(std::upper_bound(s.begin() + 1, s.end(), v) - (s.begin() + 1));
}

float rec709_to_linear(float v) {
    return v < 0.081f ? v / 4.5f : std::pow((v + 0.099f) / 1.099f, 1.0f / 0.45f);
}

float tone_map_aces(float linear, float ev) {
    return aces_curve(linear * std::exp2(ev));
}

namespace {

using Stop = std::array<float, 3>;

// matplotlib's magma at indices 0, 16, ..., 240 and 255 of its 256 entries.
constexpr Stop kMagma[17] = {
    {0.001462f, 0.000466f, 0.013866f}, {0.039608f, 0.031090f, 0.133515f},
    {0.113094f, 0.065492f, 0.276784f}, {0.211718f, 0.061992f, 0.418647f},
    {0.316654f, 0.071690f, 0.485380f}, {0.414709f, 0.110431f, 0.504662f},
    {0.512831f, 0.148179f, 0.507648f}, {0.613617f, 0.181811f, 0.498536f},
    {0.716387f, 0.214982f, 0.475290f}, {0.816914f, 0.255895f, 0.436461f},
    {0.904281f, 0.319610f, 0.388137f}, {0.960949f, 0.418323f, 0.359630f},
    {0.986700f, 0.535582f, 0.382210f}, {0.996096f, 0.653659f, 0.446213f},
    {0.996898f, 0.769591f, 0.534892f}, {0.992440f, 0.884330f, 0.640099f},
    {0.987053f, 0.991438f, 0.749504f},
};

// ColorBrewer RdBu, 7 classes, from blue (-1) to red (+1).
constexpr Stop kDiverging[7] = {
    {33 / 255.f, 102 / 255.f, 172 / 255.f},  {103 / 255.f, 169 / 255.f, 207 / 255.f},
    {209 / 255.f, 229 / 255.f, 240 / 255.f}, {247 / 255.f, 247 / 255.f, 247 / 255.f},
    {253 / 255.f, 219 / 255.f, 199 / 255.f}, {239 / 255.f, 138 / 255.f, 98 / 255.f},
    {178 / 255.f, 24 / 255.f, 43 / 255.f},
};

template <std::size_t N>
Rgb8 interpolate(const Stop (&stops)[N], float t) {
    if (!(t >= 0.0f)) t = 0.0f;  // also catches NaN
    t = std::min(t, 1.0f) * float(N - 1);
    const std::size_t i = std::min(std::size_t(t), N - 2);
    const float f = t - float(i);
    Rgb8 out{};
    for (int c = 0; c < 3; ++c) {
        const float v = stops[i][c] + f * (stops[i + 1][c] - stops[i][c]);
        out[c] = std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    }
    return out;
}

}  // namespace

Rgb8 magma(float t) {
    return interpolate(kMagma, t);
}

Rgb8 diverging(float t) {
    if (!(t == t)) t = 0.0f;
    return interpolate(kDiverging, 0.5f * (std::clamp(t, -1.0f, 1.0f) + 1.0f));
}

}  // namespace shadecheck::compare
