#pragma once
/// The constants the GL exporter and its worker (reference/gl_worker.cpp)
/// share; no other include, so that the worker links nothing of shadecheck.
namespace shadecheck::exporters::gl {

/// GL_MAX_LIGHTS is 8 in every fixed-function GL: more lights take more passes.
inline constexpr int kLightsPerPass = 8;

/// The magic first bytes of the worker's input and output files.
inline constexpr char kInputMagic[8] = {'S', 'C', 'G', 'L', 'I', 'N', '1', '\n'};
inline constexpr char kOutputMagic[8] = {'S', 'C', 'G', 'L', 'O', 'U', 'T', '1'};

}  // namespace shadecheck::exporters::gl
