#pragma once
/// The Blender fidelity table, row by row (internal to exporters/blender):
/// what each feature maps to in Cycles 3.4 and how exact that is.
#include <vector>

#include "exporters/blender/sphere_tessellation.h"
#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::blender {

/// The bound of a smooth (Phong) mesh on which Cycles' ensure_valid_reflection
/// may bend normals (fidelity_rows.cpp decides per mesh and camera): the worst
/// residual measured on the built-in teapot-phong, rounded up (tests/blender
/// bounds_test.cpp and meshes_test.cpp hold it). Meshes it cannot act on get
/// a bound derived from the 16-bit custom normals instead.
inline constexpr double kSmoothMeshBound = 2e-2;
inline constexpr double kSmoothMeshMeasured = 1.03e-2;

class Rows {
  public:
    Rows(const scene::Scene& s, scene::ShadowMode mode) : m_scene(s), m_mode(mode) {}
    /// An analytic sphere and how it was tessellated.
    void sphere(int index, const SphereTessellation& t);
    /// A mesh object (tessellated sphere, teapot, OBJ) and its shading mode.
    void mesh(int index, const scene::TriangleMesh& world, scene::Shading mode);
    /// The scene-wide rows followed by the per-object ones.
    FidelityTable finish() const;

  private:
    const scene::Scene& m_scene;
    scene::ShadowMode m_mode;
    std::vector<FidelityEntry> m_objects;
};

}  // namespace shadecheck::exporters::blender
