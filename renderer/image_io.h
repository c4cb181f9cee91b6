#pragma once
/// Render outputs (util/image_file.h): 32-bit float linear OpenEXR with the
/// AOVs as extra channels, and an 8-bit sRGB PNG of a display transform.
/// Another extension than .exr (.tif, .hdr, ...) is written through
/// OpenImageIO; a format of at most 4 channels is refused with advice.
/// Both are written to a temporary name and renamed, so a failure leaves no
/// partial file.
#include <filesystem>

#include "renderer/display.h"
#include "renderer/render.h"
#include "renderer/terms.h"

namespace shadecheck::renderer {

/// Channels R, G, B (linear), Z (view depth), N.X, N.Y, N.Z (shading normal),
/// objectId (object index + 1, 0 = background). Metadata: render time,
/// method, shading, scene name. Each of `terms` (renderer/terms.h) adds
/// three channels after them, NAME.R, NAME.G, NAME.B ("ambient.R",
/// "lights[0].diffuse.R", ...).
void write_exr(const Render& render, const std::string& scene_name,
               const std::filesystem::path& file, const std::vector<TermImage>& terms = {});

void write_png(const Render& render, Display display, const std::filesystem::path& file);

/// An RGB float image read back (tests, comparisons).
struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;
};
RgbImage read_rgb(const std::filesystem::path& file);

}  // namespace shadecheck::renderer
