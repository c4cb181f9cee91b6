#include "compare/diff_image.h"

#include <fmt/format.h>

#include <cmath>
#include <string_view>

#include "util/error.h"
#include "util/image_file.h"

namespace shadecheck::compare {

std::vector<float> difference_values(const Image& a, const Image& b,
                                     const DiffImageOptions& options) {
    require_comparable(a, b);
    std::vector<float> d(a.pixels.size());
    const float s = float(options.scale);
    for (std::size_t i = 0; i < d.size(); ++i) {
        const float v = a.pixels[i] - b.pixels[i];  // idiff: image1 − image2
        d[i] = (options.absolute ? std::abs(v) : v) * s;
    }
    return d;
}

void write_difference_image(const std::filesystem::path& file, const Image& a, const Image& b,
                            const DiffImageOptions& options) {
    const std::vector<float> d = difference_values(a, b, options);
    if (file.extension().empty())
        throw Error(ErrorKind::io,
                    fmt::format("{}: cannot write the difference image (-o): the name has no "
                                "extension, so no format is known; use e.g. .exr (float), .tif "
                                "or .png",
                                file.string()));
    image_file::WriteSpec spec;
    spec.width = a.width, spec.height = a.height;
    spec.channels = a.channels;
    spec.type = image_file::PixelType::float32;
    // Written atomically by image_file (a temporary name, then rename); EXR and
    // PNG directly, other formats through the OpenImageIO plugin.
    try {
        image_file::write(file, spec, d.data());
    } catch (const Error& e) {
        throw Error(ErrorKind::io,
                    fmt::format("cannot write the difference image (-o): {}; use e.g. .exr "
                                "(float), .tif or .png",
                                e.what()));
    }
}

}  // namespace shadecheck::compare
