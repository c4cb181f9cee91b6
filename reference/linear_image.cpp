#include "reference/linear_image.h"

#include <fmt/format.h>

#include <OpenImageIO/imageio.h>
#include <algorithm>

#include "util/atomic_write.h"
#include "scene/error.h"

namespace shadecheck::reference {

float LinearImage::max_value() const {
    return rgb.empty() ? 0.0f : *std::max_element(rgb.begin(), rgb.end());
}

LinearImage read_linear_rgb(const std::filesystem::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in)
        throw Error(fmt::format("{}: cannot read the image: {}", file.string(), OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3)
        throw Error(fmt::format("{}: expected an RGB image, got {} channel(s)", file.string(),
                                spec.nchannels));
    LinearImage img{spec.width, spec.height, {}};
    img.rgb.resize(3 * std::size_t(spec.width) * std::size_t(spec.height));
    if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, img.rgb.data()))
        throw Error(fmt::format("{}: cannot read the pixels: {}", file.string(), in->geterror()));
    in->close();
    return img;
}

void write_linear_exr(const LinearImage& image, const std::filesystem::path& file,
                      const Metadata& metadata) {
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        auto out = OIIO::ImageOutput::create(tmp.string());
        if (!out)
            throw Error(
                fmt::format("{}: cannot write OpenEXR: {}", file.string(), OIIO::geterror()));
        OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
        spec.attribute("compression", "zip");
        for (const auto& [key, value] : metadata) spec.attribute(key, value);
        if (!out->open(tmp.string(), spec) ||
            !out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()) || !out->close())
            throw Error(
                fmt::format("{}: cannot write OpenEXR: {}", file.string(), out->geterror()));
    });
}

}  // namespace shadecheck::reference
