#include "compare/image.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <limits>

#include "compare/colour.h"
#include "compare/sha256.h"
#include "util/error.h"
#include "util/image_file.h"
#include "util/read_file.h"

namespace shadecheck::compare {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

bool is_colour_channel(const std::string& n) {
    return n == "R" || n == "G" || n == "B" || n == "A" || n == "Y";
}

using image_file::Header;

int channel_index(const Header& spec, const std::string& name) {
    for (std::size_t c = 0; c < spec.channels.size(); ++c)
        if (spec.channels[c] == name) return int(c);
    return -1;
}

struct Decode {
    Transfer transfer = Transfer::linear;
    float gamma = 1.0f;
    std::string name = "linear";
};

/// The decode to linear light named by the file's colour space. Float files
/// are scene-linear unless tagged otherwise; untagged integer files are sRGB.
Decode decode_for(const Header& spec, std::vector<std::string>& warnings, const std::string& path) {
    const std::string cs = lower(spec.colorspace);
    const bool integer = !spec.floating_point;
    const float gamma = spec.gamma;
    if (cs.empty()) {
        if (!integer) return {};
        warnings.push_back(fmt::format("{}: no colour space tag; decoded as sRGB", path));
        return {Transfer::srgb, 1.0f, "sRGB"};
    }
    if (cs == "linear" || cs == "scene_linear" || cs == "lin_srgb" || cs == "lin_rec709" ||
        cs == "raw" || cs == "acescg")
        return {};
    if (cs == "srgb" || cs == "srgb_texture" || cs == "srgb_rec709_scene")
        return {Transfer::srgb, 1.0f, "sRGB"};
    if (cs == "rec709") return {Transfer::rec709, 1.0f, "Rec709"};
    if (cs.rfind("gamma", 0) == 0) {
        float g = gamma;
        if (g <= 0.0f) {
            try {
                g = std::stof(cs.substr(5));
            } catch (...) {
                g = 2.2f;
            }
        }
        if (std::abs(g - 1.0f) < 1e-6f) return {};
        return {Transfer::gamma, g, fmt::format("gamma {:g}", g)};
    }
    warnings.push_back(fmt::format("{}: unknown colour space '{}'; values taken as {}", path, cs,
                                   integer ? "sRGB" : "linear"));
    if (integer) return {Transfer::srgb, 1.0f, "sRGB"};
    return {};
}

float apply(const Decode& d, float v) {
    switch (d.transfer) {
        case Transfer::srgb:
            return srgb_to_linear(v);
        case Transfer::rec709:
            return rec709_to_linear(v);
        case Transfer::gamma:
            return v < 0.0f ? v : std::pow(v, d.gamma);
        case Transfer::linear:
            break;
    }
    return v;
}

std::unique_ptr<image_file::Reader> open_input(const std::filesystem::path& file,
                                               std::uint64_t max_pixels) {
    // A reader would open a FIFO and block, or read /dev/zero without end.
    check_regular_file(file, "image", std::numeric_limits<std::uintmax_t>::max());
    auto in = image_file::open(file);
    const Header& spec = in->header();
    const int nchannels = int(spec.channels.size());
    const std::uint64_t pixels =
        std::uint64_t(std::max(spec.width, 0)) * std::uint64_t(std::max(spec.height, 0));
    if (pixels > max_pixels)
        throw Error(ErrorKind::limit,
                    fmt::format("{}: the image is {}x{} ({} pixels), more than the limit of {} "
                                "pixels (raise it with --max-pixels)",
                                file.string(), spec.width, spec.height, pixels, max_pixels));
    if (nchannels > LoadOptions::kMaxFileChannels || spec.depth > 1)
        throw Error(
            ErrorKind::limit,
            fmt::format("{}: the image has {} channels and depth {}; at most {} channels "
                        "of a flat (depth 1) image are read",
                        file.string(), nchannels, spec.depth, LoadOptions::kMaxFileChannels));
    return in;
}

std::vector<float> read_all(image_file::Reader& in) {
    return in.read(0, int(in.header().channels.size()));
}

std::vector<float> extract(const std::vector<float>& all, int nch, int c, std::size_t n) {
    std::vector<float> out(n);
    for (std::size_t p = 0; p < n; ++p) out[p] = all[p * std::size_t(nch) + std::size_t(c)];
    return out;
}

std::vector<std::string> pick_channels(const Header& spec, const LoadOptions& options,
                                       const std::string& path) {
    std::vector<std::string> chosen;
    for (const auto& name : options.channels) {
        if (channel_index(spec, name) < 0)
            throw Error(ErrorKind::mismatch,
                        fmt::format("{}: channel '{}' requested but the file has [{}]", path, name,
                                    fmt::join(spec.channels, ", ")));
        chosen.push_back(name);
    }
    if (chosen.empty())
        for (const auto& name : spec.channels)
            if (is_colour_channel(name)) chosen.push_back(name);
    if (chosen.empty())
        throw Error(
            ErrorKind::mismatch,
            fmt::format("{}: no colour channel (R, G, B, A or Y) among [{}]; use --channels", path,
                        fmt::join(spec.channels, ", ")));
    return chosen;
}

}  // namespace

Image load_image(const std::filesystem::path& file, const LoadOptions& options) {
    auto in = open_input(file, options.max_pixels);
    const Header spec = in->header();
    const int nchannels = int(spec.channels.size());
    Image img;
    img.width = spec.width;
    img.height = spec.height;
    img.info.path = file.string();
    img.info.format = spec.format;
    img.info.colorspace = spec.colorspace;
    img.info.pixel_type = spec.pixel_type;
    img.info.display_referred = !spec.floating_point;
    img.info.file_channels = spec.channels;
    if (spec.x != 0 || spec.y != 0 || spec.full_width != spec.width ||
        spec.full_height != spec.height)
        img.warnings.push_back(fmt::format(
            "{}: data window {}x{}+{}+{} differs from display window {}x{}; comparing the data "
            "window",
            img.info.path, spec.width, spec.height, spec.x, spec.y, spec.full_width,
            spec.full_height));
    const Decode decode = decode_for(spec, img.warnings, img.info.path);
    img.info.transfer = decode.name;
    img.channels = pick_channels(spec, options, img.info.path);
    const std::vector<float> all = read_all(*in);
    const std::size_t n = img.pixel_count(), nc = img.channels.size();
    img.pixels.resize(n * nc);
    for (std::size_t k = 0; k < nc; ++k) {
        const int src = channel_index(spec, img.channels[k]);
        const bool alpha = img.channels[k] == "A";  // alpha is never colour-decoded
        for (std::size_t p = 0; p < n; ++p) {
            const float v = all[p * std::size_t(nchannels) + std::size_t(src)];
            img.pixels[p * nc + k] = alpha ? v : apply(decode, v);
        }
    }
    if (int c = channel_index(spec, "objectId"); c >= 0)
        img.object_id = extract(all, nchannels, c, n);
    if (int c = channel_index(spec, "shadow"); c >= 0) img.shadow = extract(all, nchannels, c, n);
    in.reset();
    img.info.sha256 = sha256_file(file);
    return img;
}

std::vector<float> load_plane(const std::filesystem::path& file, const std::string& channel,
                              int& width, int& height, std::uint64_t max_pixels) {
    auto in = open_input(file, max_pixels);
    const Header spec = in->header();
    width = spec.width;
    height = spec.height;
    const std::vector<float> all = read_all(*in);
    const int c = std::max(0, channel_index(spec, channel));
    return extract(all, int(spec.channels.size()), c, std::size_t(width) * std::size_t(height));
}

Image make_image(int width, int height, std::vector<std::string> channels,
                 std::vector<float> pixels) {
    Image img;
    img.width = width;
    img.height = height;
    img.channels = std::move(channels);
    img.pixels = std::move(pixels);
    img.info.transfer = "linear";
    img.info.pixel_type = "float";
    if (img.pixels.size() != img.pixel_count() * img.channels.size())
        throw Error(ErrorKind::mismatch,
                    fmt::format("make_image: {} values for {}x{}x{}", img.pixels.size(), width,
                                height, img.channels.size()));
    return img;
}

void require_comparable(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw Error(ErrorKind::mismatch,
                    fmt::format("size mismatch: A {} is {}x{}, B {} is {}x{} (never padded)",
                                a.info.path, a.width, a.height, b.info.path, b.width, b.height));
    if (a.channels != b.channels)
        throw Error(ErrorKind::mismatch,
                    fmt::format("channel mismatch: A {} has [{}], B {} has [{}]; choose common "
                                "channels with --channels",
                                a.info.path, fmt::join(a.channels, ","), b.info.path,
                                fmt::join(b.channels, ",")));
}

}  // namespace shadecheck::compare
