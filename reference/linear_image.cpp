#include "reference/linear_image.h"

#include <fmt/format.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cmath>

#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/read_file.h"

namespace shadecheck::reference {

float LinearImage::max_value() const {
    float m = 0.0f;
    for (float v : rgb) {
        if (std::isnan(v)) return v;
        m = std::max(m, v);
    }
    return m;
}

std::size_t max_image_file_bytes(const ImageExpectation& e) {
    const std::size_t side = ImageExpectation::kMaxSide;
    const std::size_t pixels =
        e.width > 0 && e.height > 0 ? std::size_t(e.width) * std::size_t(e.height) : side * side;
    return pixels * 16 + pixels * 4 + (std::size_t(1) << 20);
}

LinearImage read_linear_rgb(const std::filesystem::path& file, const ImageExpectation& expect) {
    return decode_linear_rgb(
        read_regular_file(file, "image", max_image_file_bytes(expect), {}, Links::refuse), file,
        expect);
}

LinearImage decode_linear_rgb(const std::string& bytes, const std::filesystem::path& file,
                              const ImageExpectation& expect) {
    OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
    OIIO::ImageSpec config;
    auto in = OIIO::ImageInput::open(file.string(), &config, &proxy);
    if (!in)
        throw Error(fmt::format("{}: cannot read the image: {}", file.string(), OIIO::geterror()));
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3)
        throw Error(fmt::format("{}: expected an RGB image, got {} channel(s)", file.string(),
                                spec.nchannels));
    if (spec.deep)
        throw Error(fmt::format("{}: expected a flat image, got a deep one", file.string()));
    const int max_side = ImageExpectation::kMaxSide;
    if (expect.width > 0 && (spec.width != expect.width || spec.height != expect.height))
        throw Error(fmt::format("{}: expected a {}x{} image, got {}x{}", file.string(),
                                expect.width, expect.height, spec.width, spec.height));
    if (spec.width <= 0 || spec.height <= 0 || spec.width > max_side || spec.height > max_side ||
        spec.depth != 1)
        throw Error(fmt::format("{}: expected an image of 1 to {} pixels a side, got {}x{}x{}",
                                file.string(), max_side, spec.width, spec.height, spec.depth));
    LinearImage img{spec.width, spec.height, {}};
    img.rgb.resize(3 * std::size_t(spec.width) * std::size_t(spec.height));
    if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, img.rgb.data()))
        throw Error(fmt::format("{}: cannot read the pixels (a truncated or damaged file?): {}",
                                file.string(), in->geterror()));
    in->close();
    return img;
}

void check_pixels(const LinearImage& image, double lo, double hi, const std::string& what) {
    std::size_t bad = 0, first = 0;
    for (std::size_t k = 0; k < image.rgb.size(); ++k) {
        const float v = image.rgb[k];
        if (std::isfinite(v) && v >= lo && v <= hi) continue;
        if (bad++ == 0) first = k;
    }
    if (bad == 0) return;
    const std::size_t pixel = first / 3, w = std::size_t(std::max(image.width, 1));
    throw Error(fmt::format(
        "{}: expected finite values in [{:g}, {:g}], found {:g} at pixel ({}, {}) channel {} "
        "and {} such value(s) in all",
        what, lo, hi, double(image.rgb[first]), pixel % w, pixel / w, "RGB"[first % 3], bad));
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

void write_linear_exr(const LinearImage& image, const std::vector<float>& object_id,
                      const std::filesystem::path& file, const Metadata& metadata) {
    const std::size_t n = std::size_t(image.width) * std::size_t(image.height);
    if (object_id.size() != n || image.rgb.size() != 3 * n)
        throw Error(fmt::format("{}: expected {} object ids and {} colour values, got {} and {}",
                                file.string(), n, 3 * n, object_id.size(), image.rgb.size()));
    std::vector<float> rgba(4 * n);
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t c = 0; c < 3; ++c) rgba[4 * p + c] = image.rgb[3 * p + c];
        rgba[4 * p + 3] = object_id[p];
    }
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        auto out = OIIO::ImageOutput::create(tmp.string());
        if (!out)
            throw Error(
                fmt::format("{}: cannot write OpenEXR: {}", file.string(), OIIO::geterror()));
        OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
        spec.channelnames = {"R", "G", "B", "objectId"};
        spec.alpha_channel = -1;
        spec.attribute("compression", "zip");
        for (const auto& [key, value] : metadata) spec.attribute(key, value);
        if (!out->open(tmp.string(), spec) ||
            !out->write_image(OIIO::TypeDesc::FLOAT, rgba.data()) || !out->close())
            throw Error(
                fmt::format("{}: cannot write OpenEXR: {}", file.string(), out->geterror()));
    });
}

}  // namespace shadecheck::reference
