#pragma once
// Shared by the tests that draw with the real Mesa (tests/gl/): finding the
// worker and llvmpipe (or skipping, only when the run allows it), rendering,
// the Blinn twin of a scene, and error measures against the native renderer.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <iostream>

#include "exporters/gl/exporter.h"
#include "reference/gl.h"
#include "tests/reference/povray_support.h"

namespace shadecheck::test {

/// Fails the test loudly when the worker, EGL or llvmpipe is missing, unless
/// SHADECHECK_ALLOW_SKIP=1: then the process exits with kSkipExitCode.
inline reference::GlInstall require_gl() {
    static const std::optional<reference::GlInstall> found =
        []() -> std::optional<reference::GlInstall> {
        try {
            return reference::find_gl({});
        } catch (const Error& e) {
            const char* allow = std::getenv("SHADECHECK_ALLOW_SKIP");
            if (allow && std::string(allow) == "1") {
                std::cerr << "SKIPPED (SHADECHECK_ALLOW_SKIP=1): " << e.what() << "\n";
                std::exit(kSkipExitCode);
            }
            std::cerr << "Mesa's llvmpipe is required by this test (set SHADECHECK_ALLOW_SKIP=1 "
                         "to skip): "
                      << e.what() << "\n";
            return std::nullopt;
        }
    }();
    REQUIRE(found);
    return *found;
}

inline reference::GlOptions gl_test_options() {
    reference::GlOptions o;
    o.threads = 2;
    o.timeout_seconds = 120;
    return o;
}

inline reference::GlResult render_gl(const scene::Scene& s,
                                     const exporters::gl::ExportOptions& eo = {},
                                     const reference::GlOptions& go = gl_test_options()) {
    require_gl();
    return reference::render_gl(exporters::gl::export_scene(s, eo), go);
}

/// The scene with every Phong highlight made Blinn (what GL can draw).
inline scene::Scene blinn_twin(scene::Scene s) {
    for (auto& m : s.materials) m.highlight = scene::Highlight::blinn;
    return s;
}

/// Each vertex's normal replaced by the next corner's of the first triangle
/// that uses it: what a Gouraud that lights a vertex with a neighbour's
/// normal renders.
inline scene::Scene neighbour_normals(scene::Scene s) {
    for (scene::Object& o : s.objects) {
        auto& m = o.mesh;
        if (!m.has_vertex_normals()) continue;
        std::vector<Vec3> moved = m.normals;
        std::vector<bool> done(m.normals.size(), false);
        for (const auto& t : m.triangles)
            for (std::size_t k = 0; k < 3; ++k)
                if (!done[t[k]]) {
                    moved[t[k]] = m.normals[t[(k + 1) % 3]];
                    done[t[k]] = true;
                }
        m.normals = moved;
    }
    return s;
}

/// The scene as a Gouraud that swaps two barycentric weights would shade it:
/// interpolating with (b0, b2, b1) instead of (b0, b1, b2) gives each
/// triangle's second vertex the third one's normal and the reverse, so every
/// triangle gets vertices of its own with those two normals exchanged
/// (positions, and so visibility, unchanged).
inline scene::Scene swapped_barycentrics(scene::Scene s) {
    for (scene::Object& o : s.objects) {
        auto& m = o.mesh;
        if (!m.has_vertex_normals()) continue;
        std::vector<Vec3> positions, normals;
        decltype(m.triangles) triangles;
        for (const auto& t : m.triangles) {
            const std::uint32_t first = std::uint32_t(positions.size());
            for (std::size_t k = 0; k < 3; ++k) positions.push_back(m.positions[t[k]]);
            normals.push_back(m.normals[t[0]]);
            normals.push_back(m.normals[t[2]]);
            normals.push_back(m.normals[t[1]]);
            triangles.push_back({first, first + 1, first + 2});
        }
        m.positions = std::move(positions);
        m.normals = std::move(normals);
        m.triangles = std::move(triangles);
    }
    return s;
}

/// The largest |gl − native| over masked pixels, absolute and relative to
/// max(|native|, floor).
struct Error2 {
    double absolute = 0, relative = 0;
    int worst_i = 0, worst_j = 0;
    double native_at_worst = 0, gl_at_worst = 0;
    std::size_t pixels = 0;
    std::size_t over_residual = 0;  ///< pixels with a channel over kFloatResidual relative
};

inline Error2 measure(const renderer::Render& native, const reference::LinearImage& gl,
                      const std::vector<bool>& mask, double floor = 0.01) {
    REQUIRE(gl.width == native.width);
    REQUIRE(gl.height == native.height);
    Error2 r;
    for (int j = 0; j < native.height; ++j)
        for (int i = 0; i < native.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(native.width) + std::size_t(i);
            if (!mask[p]) continue;
            ++r.pixels;
            bool over = false;
            for (std::size_t c = 0; c < 3; ++c) {
                const double n = native.rgb[3 * p + c], x = gl.rgb[3 * p + c];
                const double a = std::abs(n - x), rel = a / std::max(std::abs(n), floor);
                r.absolute = std::max(r.absolute, a);
                over |= rel > exporters::gl::kFloatResidual;
                if (rel > r.relative) {
                    r.relative = rel;
                    r.worst_i = i, r.worst_j = j, r.native_at_worst = n, r.gl_at_worst = x;
                }
            }
            r.over_residual += over;
        }
    return r;
}

}  // namespace shadecheck::test
