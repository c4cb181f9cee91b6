#include "exporters/povray/finish.h"

#include <fmt/format.h>

#include <cmath>

namespace shadecheck::exporters::povray {

FinishMapping map_finish(const scene::Material& material, double light_reach,
                         const std::string& subject) {
    FinishMapping f;
    f.pigment = material.Od;
    f.ambient = material.ka;
    f.diffuse = material.kd;
    const double lo = material.Os.minCoeff(), hi = material.Os.maxCoeff();
    f.os_scale = 0.5 * (lo + hi);
    const double ks = material.ks * f.os_scale;
    if (material.highlight == scene::Highlight::phong) {
        f.phong = ks;
        f.phong_size = material.m;
    } else {
        f.specular = ks;
        f.roughness = 1.0 / material.m;  // POV-Ray stores 1/roughness as the exponent
    }
    if (material.ks > 0 && hi - lo > 1e-12 * hi) {
        const double bound = material.ks * 0.5 * (hi - lo) * light_reach;
        FidelityEntry e{"specular_color", subject, Fidelity::approximate,
                        fmt::format("POV-Ray highlights take the light's colour: coloured Os "
                                    "written as the scalar {} (midpoint of its channels); each "
                                    "channel's highlight differs by at most ks*(max-min)/2 * "
                                    "sum f_att*Ip",
                                    f.os_scale),
                        std::nullopt};
        if (std::isfinite(bound))
            e.bound = Bound{bound, BoundKind::absolute};
        else
            e.why += " (unbounded: a light's f_att is unbounded near the geometry)";
        f.colour_entry = std::move(e);
    }
    return f;
}

}  // namespace shadecheck::exporters::povray
