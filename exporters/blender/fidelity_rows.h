#pragma once
/// The Blender fidelity table, row by row (internal to exporters/blender):
/// what each feature maps to in Cycles 3.4 and how exact that is.
#include <vector>

#include "exporters/blender/sphere_tessellation.h"
#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::blender {

/// The bound of a smooth (Phong) mesh with vertex normals: the worst residual
/// measured on the built-in smooth meshes, rounded up (tests/blender
/// meshes_test.cpp holds it; fidelity_rows.cpp says what causes it).
inline constexpr double kSmoothMeshBound = 2e-2;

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
