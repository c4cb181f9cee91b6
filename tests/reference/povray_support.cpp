#include "tests/reference/povray_support.h"
#include "tests/support/interior.h"

#include <cmath>

namespace shadecheck::test {

std::vector<bool> interior_mask(const renderer::Render& native, const std::vector<bool>* shadowed) {
    return test::interior_mask(native.width, native.height, [&](std::size_t p, std::size_t q) {
        return native.object_id[q] == native.object_id[p] &&
               !renderer::normals_crease(native, p, q) &&
               (!shadowed || (*shadowed)[q] == (*shadowed)[p]);
    });
}

std::vector<bool> shadow_mask(const scene::Scene& s, scene::Method method) {
    const renderer::Render on = render_native(s, std::nullopt, method),
                           off = render_native(s, scene::ShadowMode::none, method);
    std::vector<bool> mask(on.object_id.size());
    for (std::size_t p = 0; p < mask.size(); ++p)
        for (std::size_t c = 0; c < 3; ++c)
            if (on.rgb[3 * p + c] < off.rgb[3 * p + c] - 1e-6f) mask[p] = true;
    return mask;
}

Agreement agreement(const renderer::Render& native, const reference::LinearImage& pov,
                    const std::vector<bool>& interior, double tolerance, double relative) {
    REQUIRE(pov.width == native.width);
    REQUIRE(pov.height == native.height);
    Agreement a;
    a.pixels = interior.size();
    for (int j = 0; j < native.height; ++j)
        for (int i = 0; i < native.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(native.width) + std::size_t(i);
            bool over = false;
            double worst = 0;
            for (std::size_t c = 0; c < 3; ++c) {
                const double n = native.rgb[3 * p + c], r = pov.rgb[3 * p + c];
                worst = std::max(worst, std::abs(n - r));
                over |= std::abs(n - r) > tolerance + relative * std::abs(n);
            }
            if (!interior[p]) {
                a.differing_edges += over;
                continue;
            }
            ++a.interior;
            a.interior_over += over;
            if (worst > a.max_interior) {
                a.max_interior = worst;
                a.worst_i = i;
                a.worst_j = j;
                a.native_at_worst = native.rgb[3 * p];
                a.pov_at_worst = pov.rgb[3 * p];
            }
        }
    return a;
}

}  // namespace shadecheck::test
