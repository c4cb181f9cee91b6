// libshadecheck_oiio.so: every image format but the EXR and PNG that
// util/image_file.cpp reads and writes itself, through OpenImageIO. Loaded
// with dlopen on first use, so that a process which never meets another
// format never loads OpenImageIO and the ~265 libraries it brings.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <memory>
#include <variant>

#include "util/oiio_plugin.h"

namespace shadecheck::image_file {

namespace {

class OiioReader : public Reader {
  public:
    bool init(const char* path, const void* bytes, std::size_t size, std::string* error) {
        if (bytes) {
            m_proxy =
                std::make_unique<OIIO::Filesystem::IOMemReader>(const_cast<void*>(bytes), size);
            OIIO::ImageSpec config;
            m_in = OIIO::ImageInput::open(path, &config, m_proxy.get());
        } else {
            m_in = OIIO::ImageInput::open(path);
        }
        if (!m_in) {
            *error = OIIO::geterror();
            return false;
        }
        const OIIO::ImageSpec& spec = m_in->spec();
        Header& h = m_header;
        h.format = m_in->format_name();
        h.width = spec.width, h.height = spec.height, h.x = spec.x, h.y = spec.y;
        h.full_width = spec.full_width, h.full_height = spec.full_height;
        h.depth = spec.depth;
        h.deep = spec.deep;
        h.channels = spec.channelnames;
        h.pixel_type = spec.format.c_str();
        h.floating_point = spec.format.is_floating_point();
        h.colorspace = spec.get_string_attribute("oiio:ColorSpace");
        h.gamma = spec.get_float_attribute("oiio:Gamma", 0.0f);
        for (const auto& p : spec.extra_attribs) {
            if (p.type() == OIIO::TypeDesc::STRING)
                h.strings.emplace_back(p.name().string(), p.get_string());
            else if (p.type() == OIIO::TypeDesc::FLOAT)
                h.floats.emplace_back(p.name().string(), p.get_float());
        }
        // Count the subimages and the first one's MIP levels, then return to
        // the first level of the first subimage, the one read.
        while (m_in->seek_subimage(h.subimages, 0)) ++h.subimages;
        while (m_in->seek_subimage(0, h.mip_levels)) ++h.mip_levels;
        if (!m_in->seek_subimage(0, 0)) {
            *error = m_in->geterror();
            return false;
        }
        return true;
    }
    bool through_openimageio() const override { return true; }
    bool read_into(int first, int count, float* out, std::string& error) override {
        if (m_in->read_image(0, 0, first, first + count, OIIO::TypeDesc::FLOAT, out)) return true;
        error = m_in->geterror();
        if (error.empty()) error = "OpenImageIO gave no reason";
        return false;
    }

  private:
    std::unique_ptr<OIIO::Filesystem::IOMemReader> m_proxy;
    std::unique_ptr<OIIO::ImageInput> m_in;
};

Reader* open(const char* path, const void* bytes, std::size_t size, std::string* error) {
    auto r = std::make_unique<OiioReader>();
    if (!r->init(path, bytes, size, error)) return nullptr;
    return r.release();
}

bool write(const char* path, const WriteSpec* w, const void* data, std::string* error) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        *error = OIIO::geterror();
        return false;
    }
    const OIIO::TypeDesc type =
        w->type == PixelType::uint8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT;
    OIIO::ImageSpec spec(w->width, w->height, int(w->channels.size()), type);
    spec.channelnames = w->channels;
    if (!w->compression.empty()) spec.attribute("compression", w->compression);
    if (!w->colorspace.empty()) spec.attribute("oiio:ColorSpace", w->colorspace);
    for (const auto& [name, value] : w->attributes) {
        if (const auto* s = std::get_if<std::string>(&value))
            spec.attribute(name, *s);
        else
            spec.attribute(name, std::get<float>(value));
    }
    if (!out->open(path, spec) || !out->write_image(type, data) || !out->close()) {
        *error = out->geterror();
        return false;
    }
    return true;
}

const plugin::Api kApi{plugin::kAbiVersion, open, write};

}  // namespace

}  // namespace shadecheck::image_file

extern "C" const shadecheck::image_file::plugin::Api* shadecheck_oiio_plugin_api() {
    return &shadecheck::image_file::kApi;
}
