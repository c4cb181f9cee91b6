#pragma once
/// The camera model shared by every method: docs/design.md's pixel-centre
/// convention, camera space with x right, y up and z the view-axis depth
/// (positive in front of the eye).
#include "renderer/illumination.h"
#include "scene/scene.h"

namespace shadecheck::renderer {

/// A ray o + t·d, d unit, world space.
struct Ray {
    Vec3 o;
    Vec3 d;
};

class CameraModel {
  public:
    CameraModel(const scene::Camera& camera, int width, int height);

    /// The primary ray through continuous raster position (x, y); pixel (i, j)
    /// has its center at (i + 0.5, j + 0.5), row j counted from the top.
    Ray ray(double x, double y) const;

    /// World → camera space (x right, y up, z forward along the view axis).
    Vec3 camera_from_world(const Vec3& p) const;
    /// The raster position of a camera-space point (z > 0 for perspective).
    Vec2 raster_from_camera(const Vec3& pc) const;
    /// Distance along the view axis from the eye plane.
    double view_depth(const Vec3& p) const { return (p - m_position).dot(m_forward); }
    /// V: the unit vector from P towards the viewer (constant −forward for
    /// orthographic). Inline, so that the batch shader's loops over it vectorise.
    Vec3 to_viewer(const Vec3& P) const {
        return m_orthographic ? Vec3(-m_forward) : towards_eye(m_position, P);
    }

    bool orthographic() const { return m_orthographic; }
    /// The rasterizer's near plane and the minimum view depth of a visible hit
    /// (the same for every method so that they see the same surfaces):
    /// 1e-4 of the eye-to-look_at distance.
    double near() const { return m_near; }
    /// Half extents of the image plane at unit depth (perspective: tan of the
    /// half angles) or in world units (orthographic).
    double half_width() const { return m_half_w; }
    double half_height() const { return m_half_h; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    const Vec3& position() const { return m_position; }
    const Vec3& forward() const { return m_forward; }

  private:
    Vec3 m_position, m_forward, m_right, m_up;
    double m_half_w, m_half_h, m_near;
    int m_width, m_height;
    bool m_orthographic;
};

}  // namespace shadecheck::renderer
