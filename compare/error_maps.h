#pragma once
/// Pictures of a comparison. Error maps carry a scale bar under the image
/// (colour ramp with its end values printed), so a PNG read on its own says
/// what its colours mean. Pixels outside the compared region are mid grey;
/// pixels where a value is NaN or Inf are pure green (0, 255, 0).
#include <filesystem>

#include "compare/compare.h"
#include "compare/png_writer.h"

namespace shadecheck::compare {

/// Preview display transform: clamp linear values to [0,1], sRGB-encode
/// (an sRGB PNG thus shows as stored). NaN/Inf pixels green.
Rgb8Image preview(const Image& image);

/// The full scale of the error maps when --scale is not given: the largest
/// absolute error in the compared region (1e-6 if there is none).
double default_scale(const CompareResult& result);

/// |B − A| (max over channels) in magma, 0 to `scale`, values above saturated.
Rgb8Image abs_error_image(const CompareResult& result, double scale);
/// B − A (channel of largest |B − A|), diverging: blue where B is darker,
/// red where brighter, white at 0; −scale to +scale.
Rgb8Image signed_error_image(const CompareResult& result, double scale);
/// The FLIP map in magma, 0 to 1 (FLIP's own range). Empty if not computed.
Rgb8Image flip_image(const CompareResult& result);

/// Writes abs.png, signed.png and (if computed) flip.png into `dir`.
void write_error_maps(const CompareResult& result, const std::filesystem::path& dir, double scale);

}  // namespace shadecheck::compare
