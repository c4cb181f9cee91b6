#pragma once
/// Rendering a scene with the native renderer: one call, any method.
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "renderer/raster/shadow_map.h"
#include "renderer/world.h"
#include "scene/scene.h"

namespace shadecheck::renderer {

/// Overrides of the scene's `render` defaults (command-line options).
struct RenderOptions {
    std::optional<scene::Method> method;
    std::optional<scene::Shading> shading;
    std::optional<scene::ShadowMode> shadows;
    raster::ShadowMapSettings shadow_map;  ///< for --shadows map
    /// How Gouraud meshes interpolate their vertex colours
    /// (--gouraud-interpolation): perspective-correct (the default, as
    /// OpenGL) or in screen space (the classic scan-line Gouraud).
    GouraudInterpolation gouraud_interpolation = GouraudInterpolation::perspective;
    /// Seconds the render may take (set-up, visibility and shading): checked
    /// after each set-up step and at each block of rows or tile that is
    /// shaded; past it render() throws Error naming the limit. None: no limit.
    std::optional<double> time_limit;
    /// A diagnostic (validate/diagnose.h), never set by a render command:
    /// shadow rays to point lights are not stopped at the light, so that
    /// occluders beyond it shadow too (the `shadow-past-light` mistake).
    bool shadow_rays_past_lights = false;
};

/// std::allocator, except that resize() leaves new elements uninitialised
/// (value-initialisation is skipped; an explicit value is still written).
/// A render writes every element of its planes, so zeroing them first would
/// only cost a pass over 32 bytes a pixel before the render can start.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitializedAllocator<U>;
    };
    UninitializedAllocator() = default;
    template <class U>
    UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// One plane of a render: floats, row-major.
using Plane = std::vector<float, UninitializedAllocator<float>>;

/// A finished render: linear RGB and AOVs, row-major with row 0 at the top.
struct Render {
    int width = 0, height = 0;
    Plane rgb;        ///< 3 per pixel, linear, scene-referred
    Plane depth;      ///< view-axis depth; kBackgroundDepth where nothing was hit
    Plane normal;     ///< 3 per pixel, world-space shading normal facing the viewer
    Plane object_id;  ///< object index + 1; 0 for background
    scene::Method method = scene::Method::raster;
    scene::Shading shading = scene::Shading::phong;  ///< the mode requested
    scene::ShadowMode shadows = scene::ShadowMode::ray;
    std::vector<ShadingChoice> choices;  ///< what each object used, and why
    std::vector<std::string> warnings;
    double seconds = 0;  ///< wall time of the render (set-up, visibility, shading)
};

/// Depth written for background pixels (as Cycles does).
inline constexpr float kBackgroundDepth = 1e10f;

/// The cosine below which the shading normals of two neighbouring pixels mark
/// a geometric edge inside one object (37°): a crease, a self-intersection, or
/// an internal silhouette where renderers may flip the normal on different
/// pixels. Comparisons treat such pixels as edges, like object-id changes.
inline constexpr float kCreaseCosine = 0.8f;

/// Whether pixels p and q of `r` (row-major indices) both show a surface and
/// their shading normals make an angle past arccos(kCreaseCosine).
inline bool normals_crease(const Render& r, std::size_t p, std::size_t q) {
    if (r.object_id[p] == 0 || r.object_id[q] == 0) return false;
    float dot = 0;
    for (std::size_t c = 0; c < 3; ++c) dot += r.normal[3 * p + c] * r.normal[3 * q + c];
    return dot < kCreaseCosine;
}

/// Renders `scene`. Throws Error for a method or mode that is not available,
/// or when the render outlives options.time_limit.
Render render(const scene::Scene& scene, const RenderOptions& options = {});

/// Linear RGB at pixel (i, j).
inline Color pixel(const Render& r, int i, int j) {
    const std::size_t p = 3 * (std::size_t(j) * std::size_t(r.width) + std::size_t(i));
    return {r.rgb[p], r.rgb[p + 1], r.rgb[p + 2]};
}

}  // namespace shadecheck::renderer
