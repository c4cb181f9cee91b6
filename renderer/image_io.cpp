#include "renderer/image_io.h"

#include <fmt/format.h>

#include "scene/error.h"
#include "util/image_file.h"

namespace shadecheck::renderer {

namespace {

constexpr const char* kChannels[] = {"R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "objectId"};

std::string lower_extension(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext;
}

}  // namespace

void write_exr(const Render& r, const std::string& scene_name, const std::filesystem::path& file,
               const std::vector<TermImage>& terms) {
    constexpr int kOwn = 8;
    const std::size_t count = kOwn + 3 * terms.size();
    const std::string ext = lower_extension(file);
    // Formats of at most four channels cannot hold the AOVs: say what to do
    // instead of the format library's complaint.
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".gif" || ext == ".bmp")
        throw Error(ErrorKind::io,
                    fmt::format("{}: a render has 8 channels (R, G, B, Z, N.X, N.Y, N.Z, "
                                "objectId) and a {} file holds at most 4; write the render to "
                                ".exr and its picture with --png FILE.png",
                                file.string(), ext.substr(1)));
    image_file::WriteSpec spec;
    spec.width = r.width;
    spec.height = r.height;
    spec.channels.assign(std::begin(kChannels), std::end(kChannels));
    for (const TermImage& t : terms)
        for (const char* c : {".R", ".G", ".B"}) spec.channels.push_back(t.name + c);
    spec.type = image_file::PixelType::float32;
    spec.compression = "zip";
    spec.attributes = {{"shadecheck:scene", scene_name},
                       {"shadecheck:method", std::string(scene::to_string(r.method))},
                       {"shadecheck:shading", std::string(scene::to_string(r.shading))},
                       {"shadecheck:render_seconds", float(r.seconds)}};
    const std::size_t n = std::size_t(r.width) * std::size_t(r.height);
    std::vector<float> data(n * count);
    for (std::size_t p = 0; p < n; ++p) {
        float* d = &data[p * count];
        for (int c = 0; c < 3; ++c) {
            d[c] = r.rgb[3 * p + std::size_t(c)];
            d[4 + c] = r.normal[3 * p + std::size_t(c)];
        }
        d[3] = r.depth[p];
        d[7] = r.object_id[p];
        for (std::size_t t = 0; t < terms.size(); ++t)
            for (std::size_t c = 0; c < 3; ++c) d[kOwn + 3 * t + c] = terms[t].rgb[3 * p + c];
    }
    image_file::write(file, spec, data.data());
}

void write_png(const Render& r, Display display, const std::filesystem::path& file) {
    const image_file::WriteSpec spec =
        image_file::rgb_spec(r.width, r.height, image_file::PixelType::uint8);
    const std::vector<std::uint8_t> pixels = to_display_srgb8(r.rgb, display);
    image_file::write(file, spec, pixels.data());
}

RgbImage read_rgb(const std::filesystem::path& file) {
    auto in = image_file::open(file);
    const image_file::Header& h = in->header();
    if (h.channels.size() < 3)
        throw Error(fmt::format("{}: expected at least 3 channels, got {}", file.string(),
                                h.channels.size()));
    return {h.width, h.height, in->read(0, 3)};
}

}  // namespace shadecheck::renderer
