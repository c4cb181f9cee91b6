#pragma once
/// The shadow term S of the illumination equation, behind one interface so
/// that every shading mode asks the same question whatever answers it
/// (shadow rays through the BVH, or shadow maps).
#include <cstddef>
#include <cstdint>

#include "scene/math.h"

namespace shadecheck::renderer {

class ShadowOracle {
  public:
    virtual ~ShadowOracle() = default;
    /// S ∈ [0, 1] for light `light` (scene order) at world point P lying on
    /// `primitive`. Ng is the unit geometric normal on the side the viewer
    /// sees; the oracle offsets along ±Ng towards the light itself. Only asked
    /// for lights whose `shadows` flag is on and whose term is non-zero.
    virtual double visibility(std::size_t light, const Vec3& P, const Vec3& Ng,
                              std::uint32_t primitive) const = 0;
};

}  // namespace shadecheck::renderer
