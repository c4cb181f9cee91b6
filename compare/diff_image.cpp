#include "compare/diff_image.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <cmath>
#include <string_view>

#include "util/atomic_write.h"
#include "util/error.h"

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

namespace {

[[noreturn]] void cannot_write(const std::filesystem::path& file, const std::string& why) {
    throw Error(ErrorKind::io,
                fmt::format("{}: cannot write the difference image (-o): {}", file.string(), why));
}

std::unique_ptr<OIIO::ImageOutput> output_for(const std::filesystem::path& file) {
    const std::string ext = file.extension().string();
    if (ext.empty())
        cannot_write(file,
                     "the name has no extension, so no format is known; use e.g. .exr "
                     "(float), .tif or .png");
    auto out = OIIO::ImageOutput::create(file.string());
    if (!out)
        cannot_write(file,
                     fmt::format("no image format writes '{}'; use e.g. .exr, .tif or .png", ext));
    return out;
}

}  // namespace

void write_difference_image(const std::filesystem::path& file, const Image& a, const Image& b,
                            const DiffImageOptions& options) {
    const std::vector<float> d = difference_values(a, b, options);
    auto out = output_for(file);
    OIIO::ImageSpec spec(a.width, a.height, a.channel_count(), OIIO::TypeDesc::FLOAT);
    spec.channelnames = a.channels;
    // Encoded in memory where the format allows it, so that a full disk is
    // reported by write_text_atomically's checked writes.
    if (out->supports("ioproxy")) {
        std::vector<unsigned char> bytes;
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        if (!out->set_ioproxy(&proxy) || !out->open(file.string(), spec) ||
            !out->write_image(OIIO::TypeDesc::FLOAT, d.data()) || !out->close())
            cannot_write(file, out->geterror());
        write_text_atomically(
            file, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
        return;
    }
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        if (!out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::FLOAT, d.data()) ||
            !out->close())
            cannot_write(file, out->geterror());
    });
}

}  // namespace shadecheck::compare
