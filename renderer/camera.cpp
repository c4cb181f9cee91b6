#include "renderer/camera.h"

#include <cmath>
#include <numbers>

namespace shadecheck::renderer {

CameraModel::CameraModel(const scene::Camera& camera, int width, int height)
    : m_position(camera.position),
      m_width(width),
      m_height(height),
      m_orthographic(camera.type == scene::CameraType::orthographic) {
    const Vec3 view = camera.look_at - camera.position;
    m_forward = view.normalized();
    m_right = m_forward.cross(camera.up).normalized();
    m_up = m_right.cross(m_forward);
    const double aspect = double(width) / double(height);
    m_half_h = m_orthographic ? 0.5 * camera.height
                              : std::tan(0.5 * camera.fov_y_deg * std::numbers::pi / 180.0);
    m_half_w = aspect * m_half_h;
    m_near = 1e-4 * view.norm();
}

Ray CameraModel::ray(double x, double y) const {
    const double sx = (2.0 * x / m_width - 1.0) * m_half_w;
    const double sy = (1.0 - 2.0 * y / m_height) * m_half_h;
    if (m_orthographic) return {m_position + sx * m_right + sy * m_up, m_forward};
    return {m_position, (m_forward + sx * m_right + sy * m_up).normalized()};
}

Vec3 CameraModel::camera_from_world(const Vec3& p) const {
    const Vec3 q = p - m_position;
    return {q.dot(m_right), q.dot(m_up), q.dot(m_forward)};
}

Vec2 CameraModel::raster_from_camera(const Vec3& pc) const {
    const double sx = m_orthographic ? pc.x() : pc.x() / pc.z();
    const double sy = m_orthographic ? pc.y() : pc.y() / pc.z();
    return {0.5 * m_width * (sx / m_half_w + 1.0), 0.5 * m_height * (1.0 - sy / m_half_h)};
}

}  // namespace shadecheck::renderer
