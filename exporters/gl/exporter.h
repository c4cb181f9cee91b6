#pragma once
/// The OpenGL fixed-function exporter: a scene as the draw data the GL worker
/// (reference/gl_worker.cpp) feeds to Mesa's llvmpipe, and the fidelity table
/// that says how exactly GL's per-vertex lighting reproduces the native
/// renderer (docs/gl.md).
///
/// Everything is put in GL's eye space here, in double, and only then rounded
/// to float: eye = (x·right, y·up, −z·forward) of the native camera
/// (renderer/camera.h's axes with z negated), so the modelview matrix is the
/// identity and GL's lighting sees the same L, V, H and d as native, up to
/// single precision. The projection maps native's raster convention exactly:
/// x_ndc = (x_e/−z_e)/half_width, y the same with half_height, depth reversed
/// (1 at native's near plane, 0 at infinity) under glClipControl's [0, 1].
///
/// GL's fixed-function equation per vertex (GL 4.5 compatibility §12.2.1):
///   c = a_cs·a_cm + Σ_i att_i·[(N·L)·d_cl·d_cm + (N·L > 0)·(N·H)^s·s_cl·s_cm]
/// which is native's Blinn equation with a_cs = Ia, a_cm = ka·Od, d_cl = s_cl
/// = Ip, d_cm = kd·Od, s_cm = ks·Os, s = m and att = 1/(kc + kl·d + kq·d²).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "exporters/gl/wire.h"
#include "scene/scene.h"

namespace shadecheck::exporters::gl {

/// Bumped whenever the draw data written for a scene changes (reference
/// caches key on it).
inline constexpr int kExporterVersion = 1;

/// GL_SHININESS is limited to [0, 128] (GL 4.5 compatibility, Table 12.3).
inline constexpr double kMaxShininess = 128;
/// What single-precision lighting leaves between GL and native on most
/// interior pixels of the exact rows, relative to max(|native|, 0.01):
/// measured (docs/gl.md; tests/gl/builtin_test.cpp holds 99.5% of them to it).
inline constexpr double kFloatResidual = 1e-5;
/// The largest that residual may be on any interior pixel of a mesh (the
/// Gouraud and flat rows' stated bound): measured, 1.4e-4 on one teapot
/// pixel whose centre, 0.0013 px outside the neighbouring triangle, GL's
/// coverage (vertices snapped to 1/256 pixel) gives to that neighbour, whose
/// colour plane extended there differs by the Gouraud gradient's jump across
/// the edge times that distance (docs/gl.md; tests/gl/builtin_test.cpp
/// proves it pixel by pixel). Scene-dependent, so measured, with room;
/// single precision alone stays within 5e-5.
inline constexpr double kMeshResidual = 2e-4;

struct ExportOptions {
    std::optional<scene::Shading> shading;     ///< for meshes without their own
    std::optional<scene::ShadowMode> shadows;  ///< none: no light casts shadows
};

struct GlLight {
    std::array<float, 4> position{};  ///< eye space; w = 0 for directional (towards the light)
    std::array<float, 3> color{};     ///< Ip, GL_DIFFUSE and GL_SPECULAR
    std::array<float, 3> attenuation{1, 0, 0};  ///< kc, kl, kq
};

/// A run of triangles drawn with one material and one shading mode.
struct GlBatch {
    std::uint32_t first = 0, count = 0;  ///< vertices (3 per triangle)
    bool flat = false;                   ///< GL_FLAT (the last vertex's colour)
    std::array<float, 3> ambient{}, diffuse{}, specular{};
    float shininess = 0;
    float object_id = 0;  ///< object index + 1, drawn into the id pass
};

struct Export {
    std::string name;
    int width = 0, height = 0;
    bool orthographic = false;         ///< also: GL_LIGHT_MODEL_LOCAL_VIEWER off
    std::array<float, 16> projection;  ///< column-major
    std::array<float, 3> global_ambient{};
    std::vector<GlLight> lights;  ///< drawn kLightsPerPass a pass
    std::vector<GlBatch> batches;
    std::vector<float> positions, normals;  ///< eye space, 3 per vertex, 3 vertices per triangle
    std::optional<scene::DepthCue> depth_cue;
    Color background = Color::Zero();
    FidelityTable fidelity;  ///< renderer = "gl"

    int passes() const;  ///< light passes, ≥ 1 (the first holds the ambient term)
    std::size_t triangles() const { return positions.size() / 9; }
    /// The worker's input file (docs/gl.md, "The worker"): every byte it reads.
    std::string serialize() const;
};

/// Builds the export. Objects whose mapping is unsupported are still drawn
/// where GL can draw them (so a person can look), and their rows say why.
/// Throws Error for a scene GL cannot be given at all (a non-finite number).
Export export_scene(const scene::Scene& scene, const ExportOptions& options = {});

}  // namespace shadecheck::exporters::gl
