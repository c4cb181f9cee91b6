#include "compare/ssim.h"

namespace shadecheck::compare {

namespace {

ChannelGrid product(const ChannelGrid& a, const ChannelGrid& b) {
    ChannelGrid out(a.width, a.height);
    for (std::size_t i = 0; i < a.v.size(); ++i) out.v[i] = a.v[i] * b.v[i];
    return out;
}

}  // namespace

ChannelGrid ssim_map(const ChannelGrid& a, const ChannelGrid& b, double dynamic_range) {
    const int r = SsimConstants::window_radius;
    const std::vector<float> g = gaussian_kernel(SsimConstants::sigma, r);
    const double c1 = (SsimConstants::k1 * dynamic_range) * (SsimConstants::k1 * dynamic_range);
    const double c2 = (SsimConstants::k2 * dynamic_range) * (SsimConstants::k2 * dynamic_range);
    ChannelGrid out(a.width, a.height);
    for_each_strip(a.height, 64, [&](int y0, int y1) {
        const ChannelGrid sa = rows_with_halo(a, y0, y1, r), sb = rows_with_halo(b, y0, y1, r);
        auto blur = [&](const ChannelGrid& p) {
            return filter_columns_central(filter_rows_serial(p, g), g, r);
        };
        const ChannelGrid mu_a = blur(sa), mu_b = blur(sb);
        const ChannelGrid aa = blur(product(sa, sa)), bb = blur(product(sb, sb)),
                          ab = blur(product(sa, sb));
        float* dst = &out.v[std::size_t(y0) * std::size_t(a.width)];
        for (std::size_t i = 0; i < mu_a.v.size(); ++i) {
            const double ma = mu_a.v[i], mb = mu_b.v[i];
            const double va = aa.v[i] - ma * ma, vb = bb.v[i] - mb * mb, cov = ab.v[i] - ma * mb;
            dst[i] = float(((2.0 * ma * mb + c1) * (2.0 * cov + c2)) /
                           ((ma * ma + mb * mb + c1) * (va + vb + c2)));
        }
    });
    return out;
}

}  // namespace shadecheck::compare
