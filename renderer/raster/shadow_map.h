#pragma once
/// Shadow maps: the shadow term S answered from depth images rendered from
/// each light with the Z-buffer rasterizer (docs/shadows.md).
///
/// A point light gets a cube map: six square 90° perspective faces looking
/// along ±X, ±Y, ±Z from the light; a point P is looked up in the face of the
/// major axis of P − light, and the depth compared is that face's view-axis
/// depth (the major-axis component |P − light|∞). A directional light gets one
/// square orthographic map covering the world's bounding sphere, looking along
/// the light direction from outside it; the depth compared is the distance
/// along the light direction. Each texel keeps the view-axis depth of the
/// nearest surface at its center as a float: its relative rounding, 6e-8, is
/// far below any useful bias (one texel at 8192 texels is ≥ 8e-5 of the depth).
///
/// Bias: the receiver depth is moved towards the light by
///     bias_depth = bias · w(P) / max(|Ng·L|, kMinBiasCos)
/// world units along the map's view axis, where w(P) is the texel pitch at P
/// (the world-space width of one texel at P's depth, measured across the
/// view axis) and L the unit direction from P to the light. For a planar
/// receiver the stored depth at a texel center differs from P's by at most
/// (√2/2) · w(P) / |Ng·L|, so any bias ≥ √2/2 texel removes acne from planes
/// lit at |Ng·L| ≥ kMinBiasCos. `bias` is therefore in texels, slope-scaled.
///
/// PCF: the kernel is k × k taps one texel apart, centered on P's continuous
/// map position; each tap compares the receiver plane's depth at the tap
/// (P's depth plus the plane's depth gradient times the tap offset, the
/// gradient clamped to w / kMinBiasCos per texel) minus bias_depth with the
/// stored depth, and S is the fraction of taps that pass. Because the
/// receiver plane is followed, the bias does not grow with the kernel.
/// Taps beyond a cube face's edge reuse the edge texel; taps beyond the
/// orthographic map's edge count as lit.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/camera.h"
#include "renderer/shadows.h"
#include "renderer/world.h"

namespace shadecheck::renderer::raster {

/// The slope factor's floor: below this |Ng·L| the bias stops growing (it is
/// 20 texels there), which bounds light leaking at grazing receivers.
inline constexpr double kMinBiasCos = 0.05;

struct ShadowMapSettings {
    /// Texels per side of each map (a cube face or the orthographic map), 1..8192.
    int resolution = 2048;
    /// Slope-scaled depth bias in texels at the receiver (see above), finite and ≥ 0.
    double bias = 1.0;
    /// PCF kernel width in texels: 1 = off, 3 = 3×3, …; 1..15.
    int pcf = 1;
};

/// Throws Error when a setting is out of range (the message says which,
/// what was expected and what was found).
void validate(const ShadowMapSettings& settings);

class ShadowMaps : public ShadowOracle {
  public:
    /// Renders a map for every light whose `shadows` flag is on (none for the
    /// others), in parallel within a memory budget for the rasterizer's
    /// per-pixel buffers. Throws Error for settings out of range.
    ShadowMaps(const World& world, const ShadowMapSettings& settings = {});

    /// S ∈ [0, 1] (never NaN) for light `light` at world point P with unit
    /// geometric normal Ng (either side; only |Ng·L| is used; a zero or
    /// non-finite Ng takes the largest bias). `primitive` is not used: a map
    /// keeps depth only. P outside a map's coverage (outside the orthographic
    /// map, closer to a point light than the map's near plane, or non-finite)
    /// is lit, and so is every P for a light without a map.
    double visibility(std::size_t light, const Vec3& P, const Vec3& Ng,
                      std::uint32_t primitive) const override;

    /// The same depth images filtered with another bias and kernel width
    /// (bias sweeps re-render nothing; the images are shared). Throws Error
    /// for values out of range.
    ShadowMaps refiltered(double bias, int pcf) const;

    /// Number of map images for `light`: 6 (point), 1 (directional), 0 (no shadows).
    int face_count(std::size_t light) const;
    const ShadowMapSettings& settings() const { return m_settings; }
    /// The bounding sphere the maps are fitted to (center, radius ≥ 0).
    const Vec3& bounds_center() const { return m_center; }
    double bounds_radius() const { return m_radius; }

  private:
    /// One depth image: the camera it was rendered with and its view-axis
    /// depths, row-major, row 0 at the top, +∞ where nothing was hit.
    struct Face {
        CameraModel camera;
        Eigen::Matrix3d camera_from_world;  ///< linear part (rows: right, up, forward)
        std::vector<float> depth;
    };
    struct LightMaps {
        bool point = true;
        Vec3 position = Vec3::Zero();     ///< point lights
        Vec3 direction = -Vec3::UnitY();  ///< directional lights: the way light travels
        std::vector<Face> faces;          ///< 6 (+X, −X, +Y, −Y, +Z, −Z), 1 or none
    };
    static void render_faces(const World& world, int resolution, std::vector<LightMaps>& lights);
    /// The fraction of PCF taps around raster position (x, y) of `face` whose
    /// receiver depth (z0 + gx·dx + gy·dy per tap offset) is not behind the map.
    double filter(const Face& face, double x, double y, double z0, double gx, double gy,
                  bool clamp_to_edge) const;

    ShadowMapSettings m_settings;
    Vec3 m_center = Vec3::Zero();
    double m_radius = 0;
    std::shared_ptr<const std::vector<LightMaps>> m_lights;  ///< one per scene light
};

}  // namespace shadecheck::renderer::raster
