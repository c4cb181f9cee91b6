#pragma once
/// Images as the comparison sees them: linear light, 32-bit float, row-major
/// with row 0 at the top, channels interleaved. Files are decoded by the
/// transfer function their colour space names (sRGB PNG -> linear), so every
/// metric is computed on scene-referred values.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shadecheck::compare {

/// Where an image came from and how it was decoded.
struct ImageInfo {
    std::string path;               ///< as given; empty for images made in memory
    std::string sha256;             ///< hex digest of the file's bytes
    std::string format;             ///< OIIO format name: "openexr", "png", ...
    std::string colorspace;         ///< the file's oiio:ColorSpace ("" when untagged)
    std::string transfer;           ///< the decode applied: "linear", "sRGB", "Rec709", "gamma 2.2"
    std::string pixel_type;         ///< stored type: "half", "float", "uint8", ...
    bool display_referred = false;  ///< integer-coded (LDR) file, decoded from display encoding
    std::vector<std::string> file_channels;  ///< every channel in the file
};

/// A decoded image. `pixels` holds width*height*channels.size() linear values.
struct Image {
    int width = 0, height = 0;
    std::vector<std::string> channels;  ///< the compared channels, e.g. R, G, B
    std::vector<float> pixels;
    std::optional<std::vector<float>> object_id;  ///< "objectId" AOV: object index + 1, 0 = none
    std::optional<std::vector<float>> shadow;     ///< "shadow" AOV: > 0.5 where in shadow
    ImageInfo info;
    std::vector<std::string> warnings;  ///< e.g. an untagged PNG assumed sRGB

    std::size_t pixel_count() const { return std::size_t(width) * std::size_t(height); }
    int channel_count() const { return int(channels.size()); }
    float at(int x, int y, int c) const {
        return pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * channels.size() +
                      std::size_t(c)];
    }
};

/// Which channels to compare. Empty: the colour channels R, G, B, A, Y that
/// the file has (AOVs such as Z, N.X or objectId are never compared).
struct LoadOptions {
    std::vector<std::string> channels;
    /// Images larger than this many pixels (width × height of the data
    /// window) are refused before their pixels are read: 8192² by default
    /// (`compare --max-pixels`). Each pixel costs about 100 bytes in a comparison.
    std::uint64_t max_pixels = kDefaultMaxPixels;
    static constexpr std::uint64_t kDefaultMaxPixels = 8192ull * 8192ull;
    /// More channels than this in one file are refused (`objectId` and the
    /// like count too).
    static constexpr int kMaxFileChannels = 64;
};

/// Reads and decodes a file: only a regular file (a FIFO or a device is
/// refused without blocking), within options.max_pixels. Throws Error{io}
/// when it cannot be read, Error{limit} when it is too large, Error{mismatch}
/// when a requested channel is missing.
Image load_image(const std::filesystem::path& file, const LoadOptions& options = {});

/// Reads a single-channel mask or id image (first channel, or the channel
/// named `channel` when present), as stored, without colour decoding.
std::vector<float> load_plane(const std::filesystem::path& file, const std::string& channel,
                              int& width, int& height,
                              std::uint64_t max_pixels = LoadOptions::kDefaultMaxPixels);

/// An in-memory linear image (tests, benchmarks).
Image make_image(int width, int height, std::vector<std::string> channels,
                 std::vector<float> pixels);

/// Throws Error{mismatch} unless a and b have the same size and channels.
void require_comparable(const Image& a, const Image& b);

}  // namespace shadecheck::compare
