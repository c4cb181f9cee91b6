#include "exporters/blender/specular.h"

#include <algorithm>

namespace shadecheck::exporters::blender {

double specular_residual(bool blinn) {
    double worst = 0;
    for (const SpecularResidual& r : kSpecularResidual)
        worst = std::max(worst, blinn ? r.blinn : r.phong);
    return worst;
}

}  // namespace shadecheck::exporters::blender
