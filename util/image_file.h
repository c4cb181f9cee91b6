#pragma once
/// Image files in and out, for every part of shadecheck. OpenEXR files are
/// read and written with OpenEXR and PNG files with libpng, directly; every
/// other format (and the rare EXR layouts below) goes through OpenImageIO,
/// which lives in a plugin, libshadecheck_oiio.so, loaded on first use. So the
/// shadecheck command does not link OpenImageIO and its ~265 shared
/// libraries, and starts in a few milliseconds (docs/design.md, "Image files").
///
/// The readers present an image exactly as OpenImageIO 2.4 does: its channel
/// order (an EXR's R, G, B, A first within each layer, N.X, N.Y, N.Z in that
/// order), its colour-space tags ("Linear" for EXR; "sRGB" for a PNG with an
/// sRGB chunk or no tag, "GammaG" for a gAMA chunk), its conversion of integer
/// values to float (v · (1/max), 8- and 16-bit), its premultiplied PNG alpha.
/// The writers write the bytes OpenImageIO writes (zip level 4 EXR with its
/// capDate; PNG at zlib level 6, no filters, with sRGB, gAMA and cHRM chunks
/// and a tEXt chunk per string attribute). tests/util/image_file_test.cpp
/// holds both sides against OpenImageIO itself.
///
/// Native EXR reading covers single-part scanline files of half and float
/// channels without subsampling; tiled, multi-part, deep and uint files go
/// through OpenImageIO.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace shadecheck::image_file {

/// What a file says about its pixels (OpenImageIO's ImageSpec, the parts
/// shadecheck reads).
struct Header {
    std::string format;                   ///< "openexr", "png", or OpenImageIO's format name
    int width = 0, height = 0;            ///< the data window
    int x = 0, y = 0;                     ///< the data window's origin
    int full_width = 0, full_height = 0;  ///< the display window
    int depth = 1;
    bool deep = false;
    std::vector<std::string> channels;  ///< in OpenImageIO's order
    std::string pixel_type;             ///< "half", "float", "uint8", "uint16", ...
    bool floating_point = false;
    std::string colorspace;  ///< OpenImageIO's oiio:ColorSpace ("" when none)
    float gamma = 0.0f;      ///< oiio:Gamma (a PNG's gAMA chunk), 0 when none
    std::vector<std::pair<std::string, std::string>> strings;  ///< string metadata
    std::vector<std::pair<std::string, float>> floats;         ///< float metadata
    int subimages = 1;   ///< subimages (EXR parts) in the file; only the first is read
    int mip_levels = 1;  ///< MIP levels of the first subimage; only the first is read
};

/// An open image. Create with open() or open_memory().
class Reader {
  public:
    virtual ~Reader() = default;
    const Header& header() const { return m_header; }
    /// Every pixel of channels [first, first + count), interleaved, row 0 at
    /// the top, as float. Throws Error{io} naming the file.
    std::vector<float> read(int first, int count);
    /// Whether OpenImageIO (the plugin) decodes this file.
    virtual bool through_openimageio() const = 0;

    /// For implementations: fills `out` (width·height·count floats); false
    /// with `error` set on failure.
    virtual bool read_into(int first, int count, float* out, std::string& error) = 0;

  protected:
    Header m_header;
    std::string m_name;  ///< the file, in messages
    friend std::unique_ptr<Reader> open(const std::filesystem::path&);
    friend std::unique_ptr<Reader> open_memory(std::string_view, const std::filesystem::path&);
};

/// Opens `file` (the caller has checked that it is a regular file) and reads
/// its header. Throws Error{io} naming the file and why.
std::unique_ptr<Reader> open(const std::filesystem::path& file);

/// The same for a file's bytes already in memory (they must outlive the
/// Reader); `name` names it in messages and, for OpenImageIO, its extension
/// hints the format.
std::unique_ptr<Reader> open_memory(std::string_view bytes, const std::filesystem::path& name);

enum class PixelType { uint8, float32 };

/// What to write. Attributes are written in order, as OpenImageIO writes
/// ImageSpec attributes (an EXR header attribute each; a PNG tEXt chunk per
/// string).
struct WriteSpec {
    int width = 0, height = 0;
    std::vector<std::string> channels;
    PixelType type = PixelType::float32;
    std::string colorspace;           ///< oiio:ColorSpace: "sRGB" for a PNG gives its sRGB chunk
    std::string compression = "zip";  ///< EXR (and OpenImageIO formats that take one)
    /// A PNG's zlib level: 6 is OpenImageIO's (so the bytes are the ones it
    /// writes); report images use 1 (compare/png_writer.h), faster to write.
    int png_level = 6;
    std::vector<std::pair<std::string, std::variant<std::string, float>>> attributes;
};

/// The spec of an R, G, B image as shadecheck writes one: uint8 is an sRGB
/// picture (a PNG, no compression attribute), float32 a linear image (zip,
/// no colour-space attribute).
inline WriteSpec rgb_spec(int width, int height, PixelType type) {
    WriteSpec spec;
    spec.width = width, spec.height = height;
    spec.channels = {"R", "G", "B"};
    spec.type = type;
    if (type == PixelType::uint8) spec.colorspace = "sRGB", spec.compression.clear();
    return spec;
}

/// Writes `data` (width·height·channels values of spec.type, interleaved)
/// to `file` atomically (util/atomic_write.h), in the format its extension
/// names: .exr and .png directly, any other through OpenImageIO. Throws
/// Error{io} naming the file: no extension, a format that cannot hold the
/// image (a PNG of more than 4 channels), a failed write.
void write(const std::filesystem::path& file, const WriteSpec& spec, const void* data);

/// The PNG bytes write() writes for a .png (8-bit, 1 to 4 channels).
/// `name` names the file in messages.
std::string encode_png(const WriteSpec& spec, const std::uint8_t* data,
                       const std::filesystem::path& name);

/// Whether the OpenImageIO plugin has been loaded in this process (tests).
bool openimageio_loaded();

/// Where the plugin is looked for, in order: $SHADECHECK_OIIO_PLUGIN (only
/// it, when set); beside the running executable; ../LIBDIR/shadecheck/ from
/// it (cmake --install; LIBDIR is CMake's CMAKE_INSTALL_LIBDIR, "lib" for
/// most prefixes); the build tree.
std::vector<std::filesystem::path> plugin_candidates();

}  // namespace shadecheck::image_file
