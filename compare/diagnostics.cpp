#include "compare/diagnostics.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <numbers>
#include <unsupported/Eigen/FFT>

namespace shadecheck::compare {

Gain least_squares_gain(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
    const std::size_t nc = a.channels.size();
    auto finite_pixel = [&](std::size_t p) {
        for (std::size_t c = 0; c < nc; ++c)
            if (!std::isfinite(a.pixels[p * nc + c]) || !std::isfinite(b.pixels[p * nc + c]))
                return false;
        return true;
    };
    // Parallel sums over the masked finite pixels: Σab, Σa², then Σ(b − g·a)².
    struct Sums {
        double sab = 0, saa = 0, sr = 0;
        std::size_t n = 0;
    };
    auto sum = [&](auto&& add) {
        return tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(0, a.pixel_count(), 4096), Sums{},
            [&](const tbb::blocked_range<std::size_t>& r, Sums s) {
                for (std::size_t p = r.begin(); p < r.end(); ++p)
                    if (mask[p] && finite_pixel(p)) add(s, p);
                return s;
            },
            [](Sums x, const Sums& y) {
                x.sab += y.sab, x.saa += y.saa, x.sr += y.sr, x.n += y.n;
                return x;
            });
    };
    const Sums first = sum([&](Sums& s, std::size_t p) {
        for (std::size_t c = 0; c < nc; ++c) {
            const double va = a.pixels[p * nc + c], vb = b.pixels[p * nc + c];
            s.sab += va * vb;
            s.saa += va * va;
        }
        s.n += nc;
    });
    Gain g;
    if (first.saa <= 0.0) return g;
    g.valid = true;
    g.gain = first.sab / first.saa;
    const Sums residual = sum([&](Sums& s, std::size_t p) {
        for (std::size_t c = 0; c < nc; ++c) {
            const double r = double(b.pixels[p * nc + c]) - g.gain * double(a.pixels[p * nc + c]);
            s.sr += r * r;
        }
    });
    g.rmse_after = std::sqrt(residual.sr / double(first.n));
    return g;
}

namespace {

using Complex = std::complex<float>;
using Grid = std::vector<Complex>;  // row-major, w x h

/// The largest n <= limit whose only prime factors are 2, 3 and 5.
int smooth_size(int limit) {
    for (int n = limit; n > 1; --n) {
        int m = n;
        for (int f : {2, 3, 5})
            while (m % f == 0) m /= f;
        if (m == 1) return n;
    }
    return 1;
}

/// In-place 2D FFT (forward or inverse, inverse scaled by 1/(w·h)).
void fft2(Grid& g, int w, int h, bool inverse) {
    tbb::enumerable_thread_specific<Eigen::FFT<float>> ffts;
    tbb::parallel_for(0, h, [&](int y) {
        Grid in(g.begin() + std::ptrdiff_t(y) * w, g.begin() + std::ptrdiff_t(y + 1) * w), out;
        auto& fft = ffts.local();
        inverse ? fft.inv(out, in) : fft.fwd(out, in);
        std::copy(out.begin(), out.end(), g.begin() + std::ptrdiff_t(y) * w);
    });
    tbb::parallel_for(0, w, [&](int x) {
        Grid in(static_cast<std::size_t>(h)), out;
        for (int y = 0; y < h; ++y)
            in[std::size_t(y)] = g[std::size_t(y) * std::size_t(w) + std::size_t(x)];
        auto& fft = ffts.local();
        inverse ? fft.inv(out, in) : fft.fwd(out, in);
        for (int y = 0; y < h; ++y)
            g[std::size_t(y) * std::size_t(w) + std::size_t(x)] = out[std::size_t(y)];
    });
}

/// Centred crop, mean removed, Hann window; returns false if the crop is flat.
bool windowed_crop(const ChannelGrid& p, int w, int h, Grid& out) {
    const int x0 = (p.width - w) / 2, y0 = (p.height - h) / 2;
    double mean = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) mean += p(x0 + x, y0 + y);
    mean /= double(w) * double(h);
    auto hann = [](int n) {
        std::vector<double> v(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i)
            v[std::size_t(i)] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * (i + 0.5) / n);
        return v;
    };
    const std::vector<double> wx = hann(w), wy = hann(h);
    out.resize(std::size_t(w) * std::size_t(h));
    double energy = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v =
                (double(p(x0 + x, y0 + y)) - mean) * wx[std::size_t(x)] * wy[std::size_t(y)];
            out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = float(v);
            energy += v * v;
        }
    return energy > 1e-20;
}

/// Sub-pixel part by one symmetric Lucas–Kanade step: with B'(x) = B(x + n),
/// B' − A ≈ −δ·g + γ·A + β, g the mean of both images' central-difference
/// gradients; the gain γ and offset β keep a brightness change from reading
/// as a shift. Least squares over the crop (2-px margin).
std::pair<double, double> refine(const ChannelGrid& a, const ChannelGrid& b, int nx, int ny, int x0,
                                 int y0, int w, int h) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    for (int y = std::max(y0, 0) + 2; y < y0 + h - 2; ++y)
        for (int x = std::max(x0, 0) + 2; x < x0 + w - 2; ++x) {
            const int xb = x + nx, yb = y + ny;
            if (xb < 1 || yb < 1 || xb >= b.width - 1 || yb >= b.height - 1) continue;
            const double gx = 0.25 * (a(x + 1, y) - a(x - 1, y) + b(xb + 1, yb) - b(xb - 1, yb));
            const double gy = 0.25 * (a(x, y + 1) - a(x, y - 1) + b(xb, yb + 1) - b(xb, yb - 1));
            const Eigen::Vector4d j(-gx, -gy, a(x, y), 1.0);
            m.noalias() += j * j.transpose();
            rhs += j * (double(b(xb, yb)) - double(a(x, y)));
        }
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(m);
    if (ldlt.info() != Eigen::Success || !(m(0, 0) > 0.0) || !(m(1, 1) > 0.0)) return {0.0, 0.0};
    const Eigen::Vector4d p = ldlt.solve(rhs);
    if (!p.allFinite()) return {0.0, 0.0};
    return {p[0], p[1]};
}

}  // namespace

Shift phase_correlation_shift(const ChannelGrid& a, const ChannelGrid& b) {
    Shift s;
    if (a.width < 8 || a.height < 8) return s;
    const int w = smooth_size(std::min(a.width, 512)), h = smooth_size(std::min(a.height, 512));
    Grid fa, fb;
    if (!windowed_crop(a, w, h, fa) || !windowed_crop(b, w, h, fb)) return s;
    fft2(fa, w, h, false);
    fft2(fb, w, h, false);
    for (std::size_t i = 0; i < fa.size(); ++i) {
        const Complex r = fb[i] * std::conj(fa[i]);
        const float m = std::abs(r);
        fa[i] = m > 1e-12f ? r / m : Complex(0.0f);
    }
    fft2(fa, w, h, true);
    std::size_t best = 0;
    for (std::size_t i = 1; i < fa.size(); ++i)
        if (fa[i].real() > fa[best].real()) best = i;
    const int px = int(best % std::size_t(w)), py = int(best / std::size_t(w));
    s.valid = true;
    s.peak = fa[best].real();
    const int nx = px > w / 2 ? px - w : px, ny = py > h / 2 ? py - h : py;
    const auto [fx, fy] = refine(a, b, nx, ny, (a.width - w) / 2, (a.height - h) / 2, w, h);
    s.dx = nx + fx;
    s.dy = ny + fy;
    s.crop_width = w;
    s.crop_height = h;
    return s;
}

}  // namespace shadecheck::compare
