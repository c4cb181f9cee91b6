#include "renderer/image_io.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include "scene/error.h"
#include "util/atomic_write.h"

namespace shadecheck::renderer {

namespace {

void write_with_oiio(const std::filesystem::path& target, const OIIO::ImageSpec& spec,
                     OIIO::TypeDesc type, const void* data) {
    write_atomically(target, [&](const std::filesystem::path& tmp) {
        auto out = OIIO::ImageOutput::create(tmp.string());
        if (!out)
            throw Error(fmt::format("{}: cannot write: {}", target.string(), OIIO::geterror()));
        if (!out->open(tmp.string(), spec) || !out->write_image(type, data) || !out->close())
            throw Error(fmt::format("{}: cannot write: {}", target.string(), out->geterror()));
    });
}

}  // namespace

void write_exr(const Render& r, const std::string& scene_name, const std::filesystem::path& file) {
    constexpr int kChannels = 8;
    OIIO::ImageSpec spec(r.width, r.height, kChannels, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "objectId"};
    spec.z_channel = 3;
    spec.attribute("compression", "zip");
    spec.attribute("shadecheck:scene", scene_name);
    spec.attribute("shadecheck:method", scene::to_string(r.method));
    spec.attribute("shadecheck:shading", scene::to_string(r.shading));
    spec.attribute("shadecheck:render_seconds", float(r.seconds));
    const std::size_t n = std::size_t(r.width) * std::size_t(r.height);
    std::vector<float> data(n * kChannels);
    for (std::size_t p = 0; p < n; ++p) {
        float* d = &data[p * kChannels];
        for (int c = 0; c < 3; ++c) {
            d[c] = r.rgb[3 * p + std::size_t(c)];
            d[4 + c] = r.normal[3 * p + std::size_t(c)];
        }
        d[3] = r.depth[p];
        d[7] = r.object_id[p];
    }
    write_with_oiio(file, spec, OIIO::TypeDesc::FLOAT, data.data());
}

void write_png(const Render& r, Display display, const std::filesystem::path& file) {
    OIIO::ImageSpec spec(r.width, r.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    const std::vector<std::uint8_t> pixels = to_display_srgb8(r.rgb, display);
    write_with_oiio(file, spec, OIIO::TypeDesc::UINT8, pixels.data());
}

RgbImage read_rgb(const std::filesystem::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) throw Error(fmt::format("{}: cannot read: {}", file.string(), OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3)
        throw Error(
            fmt::format("{}: expected at least 3 channels, got {}", file.string(), spec.nchannels));
    RgbImage img{spec.width, spec.height, {}};
    img.rgb.resize(std::size_t(spec.width) * std::size_t(spec.height) * 3);
    if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, img.rgb.data()))
        throw Error(fmt::format("{}: cannot read: {}", file.string(), in->geterror()));
    return img;
}

}  // namespace shadecheck::renderer
