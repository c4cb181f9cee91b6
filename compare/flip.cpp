#include "compare/flip.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "compare/fast_math.h"
#include "compare/vector_clones.h"

namespace shadecheck::compare {

namespace {

using F = FlipConstants;
constexpr double kPi = std::numbers::pi;
// D65 white of the matrix below: the XYZ of linear RGB (1, 1, 1).
constexpr float kWhite[3] = {0.9504559f, 1.0f, 1.0890578f};

struct Vec3 {
    float x, y, z;
};

Vec3 rgb_to_xyz(Vec3 c) {  // linear sRGB/Rec.709 primaries, D65
    return {0.4123908f * c.x + 0.3575843f * c.y + 0.1804808f * c.z,
            0.2126390f * c.x + 0.7151687f * c.y + 0.0721923f * c.z,
            0.0193308f * c.x + 0.1191948f * c.y + 0.9505322f * c.z};
}

Vec3 xyz_to_rgb(Vec3 c) {
    return {3.2409699f * c.x - 1.5373832f * c.y - 0.4986108f * c.z,
            -0.9692436f * c.x + 1.8759675f * c.y + 0.0415551f * c.z,
            0.0556301f * c.x - 0.2039770f * c.y + 1.0569715f * c.z};
}

/// YCxCz (linear opponent space of the paper): Y = 116·Y/Yn − 16, Cx = 500·(X/Xn − Y/Yn),
/// Cz = 200·(Y/Yn − Z/Zn).
Vec3 xyz_to_ycxcz(Vec3 c) {
    const float x = c.x / kWhite[0], y = c.y / kWhite[1], z = c.z / kWhite[2];
    return {116.0f * y - 16.0f, 500.0f * (x - y), 200.0f * (y - z)};
}

Vec3 ycxcz_to_xyz(Vec3 c) {
    const float y = (c.x + 16.0f) / 116.0f;
    return {(y + c.y / 500.0f) * kWhite[0], y * kWhite[1], (y - c.z / 200.0f) * kWhite[2]};
}

[[gnu::always_inline]] inline float lab_f(float t) {
    constexpr float d = 6.0f / 29.0f;
    return t > d * d * d ? cbrt_fast(t) : t / (3.0f * d * d) + 4.0f / 29.0f;  // cbrt_fast: ≤ 1 ulp
}

/// CIELAB (D65) with the Hunt adjustment of the paper: a, b scaled by 0.01·L.
[[gnu::always_inline]] inline Vec3 xyz_to_hunt_lab(Vec3 c) {
    const float fx = lab_f(c.x / kWhite[0]), fy = lab_f(c.y / kWhite[1]),
                fz = lab_f(c.z / kWhite[2]);
    const float L = 116.0f * fy - 16.0f;
    return {L, 0.01f * L * 500.0f * (fx - fy), 0.01f * L * 200.0f * (fy - fz)};
}

/// HyAB (Abasi et al. 2020): city-block in L, Euclidean in (a, b).
float hyab(Vec3 p, Vec3 q) {
    const float da = p.y - q.y, db = p.z - q.z;  // bounded values: no hypot needed
    return std::abs(p.x - q.x) + std::sqrt(da * da + db * db);
}

/// One Gaussian of a CSF, exp(-π²x²/b) at x = i/ppd degrees, normalised to sum 1;
/// `sum` receives the unnormalised sum.
std::vector<float> csf_kernel(double b, double ppd, int radius, double& sum) {
    std::vector<double> k(std::size_t(2 * radius + 1));
    sum = 0.0;
    for (int i = -radius; i <= radius; ++i) {
        const double x = double(i) / ppd;
        sum += k[std::size_t(i + radius)] = std::exp(-kPi * kPi * x * x / b);
    }
    std::vector<float> out(k.size());
    for (std::size_t i = 0; i < k.size(); ++i) out[i] = float(k[i] / sum);
    return out;
}

struct FeatureKernels {
    std::vector<float> g, dg, ddg;
};

/// Gaussian (sum 1) and its first and second derivatives, whose positive and
/// negative weights are each normalised to sum +1 and −1.
FeatureKernels feature_kernels(double ppd) {
    const double sigma = 0.5 * F::gw * ppd;
    const int radius = int(std::ceil(3.0 * sigma));
    std::vector<double> g, dg, ddg;
    double gs = 0, dpos = 0, dneg = 0, ddpos = 0, ddneg = 0;
    for (int i = -radius; i <= radius; ++i) {
        const double x = i, gi = std::exp(-x * x / (2.0 * sigma * sigma));
        const double d = -x * gi, dd = (x * x / (sigma * sigma) - 1.0) * gi;
        g.push_back(gi), dg.push_back(d), ddg.push_back(dd);
        gs += gi;
        (d > 0 ? dpos : dneg) += std::abs(d);
        (dd > 0 ? ddpos : ddneg) += std::abs(dd);
    }
    FeatureKernels k;
    for (std::size_t i = 0; i < g.size(); ++i) {
        k.g.push_back(float(g[i] / gs));
        k.dg.push_back(float(dg[i] / (dg[i] > 0 ? dpos : dneg)));
        k.ddg.push_back(float(ddg[i] / (ddg[i] > 0 ? ddpos : ddneg)));
    }
    return k;
}

/// Every kernel of one FLIP evaluation. The CSF of each opponent channel is
/// a sum of two Gaussians normalised to total weight 1: weight[0]·k1 ⊗ k1 +
/// weight[1]·k2 ⊗ k2 with each k normalised to sum 1.
struct Kernels {
    std::vector<float> csf[3][2];
    float weight[3][2] = {};
    FeatureKernels feature;
    int halo = 0;
};

Kernels kernels(double ppd) {
    Kernels k;
    const double bmax = *std::max_element(std::begin(F::b1), std::end(F::b1));
    const int radius = int(std::ceil(3.0 * std::sqrt(bmax / (2.0 * kPi * kPi)) * ppd));
    for (int ch = 0; ch < 3; ++ch) {
        double s1 = 0, s2 = 0;
        k.csf[ch][0] = csf_kernel(F::b1[ch], ppd, radius, s1);
        k.csf[ch][1] = csf_kernel(F::b2[ch], ppd, radius, s2);
        const double w1 = F::a1[ch] * std::sqrt(kPi / F::b1[ch]) * s1 * s1;
        const double w2 = F::a2[ch] * std::sqrt(kPi / F::b2[ch]) * s2 * s2;
        k.weight[ch][0] = float(w1 / (w1 + w2));
        k.weight[ch][1] = float(w2 / (w1 + w2));
    }
    k.feature = feature_kernels(ppd);
    k.halo = std::max(radius, int(k.feature.g.size() / 2));
    return k;
}

using Planes3 = std::array<ChannelGrid, 3>;

/// The strip's opponent planes filtered by the contrast sensitivity functions
/// (central rows only).
Planes3 csf_filter(const Planes3& ycxcz, const Kernels& k) {
    Planes3 out;
    for (int ch = 0; ch < 3; ++ch) {
        auto filtered = [&](int term) {
            const auto& kk = k.csf[ch][term];
            return filter_columns_central(filter_rows_serial(ycxcz[std::size_t(ch)], kk), kk,
                                          k.halo);
        };
        out[std::size_t(ch)] = filtered(0);
        if (k.weight[ch][1] <= 0.0f) continue;
        const ChannelGrid second = filtered(1);
        ChannelGrid& p = out[std::size_t(ch)];
        for (std::size_t i = 0; i < p.v.size(); ++i)
            p.v[i] = k.weight[ch][0] * p.v[i] + k.weight[ch][1] * second.v[i];
    }
    return out;
}

/// A strip of linear RGB converted in place to YCxCz.
Planes3 ycxcz_strip(Planes3 in) {
    for (std::size_t i = 0; i < in[0].v.size(); ++i) {
        const Vec3 c = xyz_to_ycxcz(rgb_to_xyz({in[0].v[i], in[1].v[i], in[2].v[i]}));
        in[0].v[i] = c.x, in[1].v[i] = c.y, in[2].v[i] = c.z;
    }
    return in;
}

/// The colour pipeline's per-pixel error in [0,1], before the feature term.
SHADECHECK_VECTOR_CLONES ChannelGrid colour_difference(const Planes3& r, const Planes3& t,
                                                       float cmax) {
    const float pccmax = float(F::pc) * cmax;
    ChannelGrid out(r[0].width, r[0].height);
    auto lab = [](const Planes3& p, std::size_t i) {
        Vec3 rgb = xyz_to_rgb(ycxcz_to_xyz({p[0].v[i], p[1].v[i], p[2].v[i]}));
        rgb = {std::clamp(rgb.x, 0.0f, 1.0f), std::clamp(rgb.y, 0.0f, 1.0f),
               std::clamp(rgb.z, 0.0f, 1.0f)};
        return xyz_to_hunt_lab(rgb_to_xyz(rgb));
    };
    for (std::size_t i = 0; i < out.v.size(); ++i) {
        float e = pow_fast(hyab(lab(r, i), lab(t, i)), float(F::qc));
        e = e < pccmax ? e * float(F::pt) / pccmax
                       : float(F::pt) + (e - pccmax) / (cmax - pccmax) * (1.0f - float(F::pt));
        out.v[i] = e;
    }
    return out;
}

struct Features {
    ChannelGrid edge, point;  // gradient magnitudes of the 1st and 2nd derivative filters
};

Features features(const ChannelGrid& y, const Kernels& k) {
    // Normalised achromatic channel (Y + 16) / 116, i.e. Y/Yn.
    ChannelGrid l(y.width, y.height);
    for (std::size_t i = 0; i < y.v.size(); ++i) l.v[i] = (y.v[i] + 16.0f) / 116.0f;
    const FeatureKernels& f = k.feature;
    const ChannelGrid rd = filter_rows_serial(l, f.dg), rdd = filter_rows_serial(l, f.ddg),
                      rg = filter_rows_serial(l, f.g);
    const ChannelGrid ex = filter_columns_central(rd, f.g, k.halo),
                      px = filter_columns_central(rdd, f.g, k.halo);
    const ChannelGrid ey = filter_columns_central(rg, f.dg, k.halo),
                      py = filter_columns_central(rg, f.ddg, k.halo);
    Features out{ChannelGrid(ex.width, ex.height), ChannelGrid(ex.width, ex.height)};
    for (std::size_t i = 0; i < ex.v.size(); ++i) {
        out.edge.v[i] = std::sqrt(ex.v[i] * ex.v[i] + ey.v[i] * ey.v[i]);
        out.point.v[i] = std::sqrt(px.v[i] * px.v[i] + py.v[i] * py.v[i]);
    }
    return out;
}

/// FLIP = Δc^(1 − Δf) with Δf = (max(|Δedge|, |Δpoint|)/√2)^qf, into `out`.
SHADECHECK_VECTOR_CLONES void combine(const ChannelGrid& colour, const Features& fr,
                                      const Features& ft, float* out) {
    static_assert(F::qf == 0.5, "the feature exponent is taken as a square root");
    const float inv_sqrt2 = float(1.0 / std::sqrt(2.0));
    for (std::size_t i = 0; i < colour.v.size(); ++i) {
        const float df = std::max(std::abs(fr.edge.v[i] - ft.edge.v[i]),
                                  std::abs(fr.point.v[i] - ft.point.v[i]));
        out[i] = pow_fast(colour.v[i], 1.0f - std::sqrt(inv_sqrt2 * df));
    }
}

}  // namespace

double flip_cmax() {
    const Vec3 green = xyz_to_hunt_lab(rgb_to_xyz({0, 1, 0}));
    const Vec3 blue = xyz_to_hunt_lab(rgb_to_xyz({0, 0, 1}));
    return std::pow(double(hyab(green, blue)), F::qc);
}

ChannelGrid flip_map(const RgbPlanes& reference, const RgbPlanes& test, double ppd) {
    auto rows = [](const RgbPlanes& rgb) {
        return [&rgb](int y0, int y1, int halo) {
            return RgbPlanes{rows_with_halo(rgb[0], y0, y1, halo),
                             rows_with_halo(rgb[1], y0, y1, halo),
                             rows_with_halo(rgb[2], y0, y1, halo)};
        };
    };
    return flip_map(rows(reference), rows(test), reference[0].width, reference[0].height, ppd);
}

ChannelGrid flip_map(const RgbRows& reference, const RgbRows& test, int width, int height,
                     double ppd) {
    const Kernels k = kernels(ppd);
    const float cmax = float(flip_cmax());
    ChannelGrid error(width, height);
    // Strips of 128 rows: each is filtered on its own with a halo, in parallel.
    for_each_strip(error.height, 128, [&](int y0, int y1) {
        const Planes3 yr = ycxcz_strip(reference(y0, y1, k.halo)),
                      yt = ycxcz_strip(test(y0, y1, k.halo));
        const ChannelGrid colour = colour_difference(csf_filter(yr, k), csf_filter(yt, k), cmax);
        const Features fr = features(yr[0], k), ft = features(yt[0], k);
        combine(colour, fr, ft, &error.v[std::size_t(y0) * std::size_t(error.width)]);
    });
    return error;
}

}  // namespace shadecheck::compare
