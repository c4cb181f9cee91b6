#include "compare/png_writer.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <string_view>

#include "util/atomic_write.h"
#include "util/error.h"

namespace shadecheck::compare {

void write_png(const std::filesystem::path& file, const Rgb8Image& image) {
    // Encoded in memory, then written with checked writes: OpenImageIO's PNG
    // writer does not report a short write (a full disk gave a truncated PNG
    // and success).
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create("png");
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out || !out->set_ioproxy(&proxy) || !out->open(file.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) || !out->close())
        throw Error(ErrorKind::io, fmt::format("{}: cannot encode the PNG: {}", file.string(),
                                               out ? out->geterror() : OIIO::geterror()));
    write_text_atomically(
        file, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace shadecheck::compare
