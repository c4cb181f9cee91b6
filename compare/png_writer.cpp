#include "compare/png_writer.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <unistd.h>

#include <fstream>
#include <system_error>

#include "compare/error.h"

namespace shadecheck::compare {

namespace {

std::filesystem::path temporary_for(const std::filesystem::path& file) {
    return file.parent_path() /
           fmt::format(".{}.tmp{}{}", file.filename().string(), ::getpid(), file.extension().string());
}

void commit(const std::filesystem::path& tmp, const std::filesystem::path& file) {
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(ErrorKind::io, fmt::format("{}: cannot write: {}", file.string(), ec.message()));
    }
}

}  // namespace

void write_png(const std::filesystem::path& file, const Rgb8Image& image) {
    const std::filesystem::path tmp = temporary_for(file);
    auto out = OIIO::ImageOutput::create("png");
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out || !out->open(tmp.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) || !out->close()) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw Error(ErrorKind::io, fmt::format("{}: cannot write: {}", file.string(),
                                               out ? out->geterror() : OIIO::geterror()));
    }
    commit(tmp, file);
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
    const std::filesystem::path tmp = temporary_for(file);
    {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        f.close();
        if (!f) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw Error(ErrorKind::io, fmt::format("{}: cannot write", file.string()));
        }
    }
    commit(tmp, file);
}

}  // namespace shadecheck::compare
