#include "tests/reference/povray_support.h"

#include <cmath>

namespace shadecheck::test {

namespace {

/// The cosine below which two neighbours' shading normals mark a geometric
/// edge inside one object: a crease, a self-intersection, or an internal
/// silhouette where POV-Ray's per-pixel normal flip differs (37°).
constexpr float kCreaseCosine = 0.8f;

bool normals_break(const renderer::Render& r, std::size_t p, std::size_t q) {
    if (r.object_id[p] == 0 || r.object_id[q] == 0) return false;
    float dot = 0;
    for (std::size_t c = 0; c < 3; ++c) dot += r.normal[3 * p + c] * r.normal[3 * q + c];
    return dot < kCreaseCosine;
}

}  // namespace

std::vector<bool> interior_mask(const renderer::Render& native, const std::vector<bool>* shadowed) {
    const int W = native.width, H = native.height;
    std::vector<bool> mask(std::size_t(W) * std::size_t(H), false);
    for (int j = 1; j + 1 < H; ++j)
        for (int i = 1; i + 1 < W; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            bool edge = false;
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    const std::size_t q =
                        std::size_t(j + dj) * std::size_t(W) + std::size_t(i + di);
                    edge |=
                        native.object_id[q] != native.object_id[p] || normals_break(native, p, q);
                    if (shadowed) edge |= (*shadowed)[q] != (*shadowed)[p];
                }
            mask[p] = !edge;
        }
    return mask;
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
