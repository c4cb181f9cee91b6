#include "reference/linear_image.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "scene/error.h"
#include "util/image_file.h"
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
    std::unique_ptr<image_file::Reader> in;
    try {
        in = image_file::open_memory(bytes, file);
    } catch (const Error& e) {
        // The reader says "FILE: cannot read: WHY"; this reader's message
        // names the image.
        std::string why = e.what();
        const std::string prefix = file.string() + ": cannot read: ";
        if (why.rfind(prefix, 0) == 0) why = why.substr(prefix.size());
        throw Error(fmt::format("{}: cannot read the image: {}", file.string(), why));
    }
    const image_file::Header& spec = in->header();
    if (spec.channels.size() < 3)
        throw Error(fmt::format("{}: expected an RGB image, got {} channel(s)", file.string(),
                                spec.channels.size()));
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
    std::string why;
    if (!in->read_into(0, 3, img.rgb.data(), why))
        throw Error(fmt::format("{}: cannot read the pixels (a truncated or damaged file?): {}",
                                file.string(), why));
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
    image_file::WriteSpec spec =
        image_file::rgb_spec(image.width, image.height, image_file::PixelType::float32);
    for (const auto& [key, value] : metadata) spec.attributes.emplace_back(key, value);
    image_file::write(file, spec, image.rgb.data());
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
    image_file::WriteSpec spec =
        image_file::rgb_spec(image.width, image.height, image_file::PixelType::float32);
    spec.channels.push_back("objectId");
    for (const auto& [key, value] : metadata) spec.attributes.emplace_back(key, value);
    image_file::write(file, spec, rgba.data());
}

}  // namespace shadecheck::reference
