#pragma once
/// The gate map of a comparison: each pixel's error as a fraction of its own
/// region's gate (gate_plan.h), on a fixed scale whose top is the gate, with
/// the pixels over their gate outlined. Unlike compare's |B−A| map, whose
/// scale is the image's own maximum, a passing comparison never looks
/// alarming and a failing one never hides under one bright pixel.
#include <cstdint>
#include <vector>

#include "compare/image.h"
#include "compare/png_writer.h"
#include "validate/gate_plan.h"

namespace shadecheck::validate {

/// Per pixel: min(|B−A| / abs, rel error / rel) over the worst channel, so
/// that a value above 1 is exactly a pixel evaluate_plan counts as over (a
/// threshold of 0 leaves the other test alone); infinite where a value is not
/// finite; -1 outside `only`.
std::vector<float> gate_ratio(const GatePlan& plan, const compare::Image& a,
                              const compare::Image& b,
                              const std::vector<std::uint8_t>* only = nullptr);

/// How many times each pixel is drawn in the gate map: so that a small image
/// is at least 256 pixels wide and an outline fits inside a pixel (1 to 8).
int gate_map_zoom(int width);

/// The picture of gate_ratio: magma from 0 (black) to 1 (the gate, pale
/// yellow), each pixel drawn gate_map_zoom(width) times; a pixel over the gate
/// is filled with the top colour and outlined in cyan (#00c8ff) on the sides
/// where its neighbour is not over; grey outside the compared pixels.
compare::Rgb8Image gate_map_image(const std::vector<float>& ratio, int width, int height);

}  // namespace shadecheck::validate
