#include "util/image_file.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <dlfcn.h>
#include <fmt/format.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <csetjmp>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "util/atomic_write.h"
#include "util/error.h"
#include "util/oiio_plugin.h"
#include "util/read_file.h"

namespace shadecheck::image_file {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower((unsigned char)x) == std::tolower((unsigned char)y);
           });
}

// ---------------------------------------------------------------- the plugin

std::atomic<bool> g_plugin_loaded{false};

struct Plugin {
    const plugin::Api* api = nullptr;
    std::string error;  ///< why it could not be loaded
};

std::filesystem::path executable_folder() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

Plugin& the_plugin() {
    static Plugin plugin;
    static std::once_flag once;
    std::call_once(once, [] {
        std::string tried;
        for (const auto& path : plugin_candidates()) {
            std::error_code ec;
            if (!std::filesystem::exists(path, ec)) continue;
            void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                tried += fmt::format("; {}", ::dlerror());
                continue;
            }
            using Entry = const plugin::Api* (*)();
            auto entry = reinterpret_cast<Entry>(::dlsym(handle, "shadecheck_oiio_plugin_api"));
            const plugin::Api* api = entry ? entry() : nullptr;
            if (!api || api->abi_version != plugin::kAbiVersion) {
                tried += fmt::format("; {}: not a plugin of this build", path.string());
                ::dlclose(handle);
                continue;
            }
            plugin.api = api;
            g_plugin_loaded = true;
            return;
        }
        std::string where;
        for (const auto& path : plugin_candidates())
            where += (where.empty() ? "" : ", ") + path.string();
        plugin.error = fmt::format(
            "libshadecheck_oiio.so, which reads and writes it through "
            "OpenImageIO, could not be loaded (looked for {}{})",
            where, tried);
    });
    return plugin;
}

const plugin::Api& require_plugin(const std::string& file, std::string_view what) {
    const Plugin& p = the_plugin();
    if (!p.api)
        throw Error(ErrorKind::io,
                    fmt::format("{}: cannot {} this format: {}", file, what, p.error));
    return *p.api;
}

// ------------------------------------------------------------- EXR reading

/// An EXR file's bytes in memory as an OpenEXR stream.
class MemoryIStream : public Imf::IStream {
  public:
    MemoryIStream(std::string_view bytes, const std::string& name)
        : Imf::IStream(name.c_str()), m_bytes(bytes) {}
    bool read(char c[], int n) override {
        if (n < 0 || m_pos > m_bytes.size() || std::size_t(n) > m_bytes.size() - m_pos)
            throw std::runtime_error("unexpected end of file (a truncated file?)");
        std::memcpy(c, m_bytes.data() + m_pos, std::size_t(n));
        m_pos += std::size_t(n);
        return m_pos < m_bytes.size();
    }
    uint64_t tellg() override { return m_pos; }
    void seekg(uint64_t pos) override { m_pos = std::size_t(pos); }

  private:
    std::string_view m_bytes;
    std::size_t m_pos = 0;
};

/// OpenImageIO's channel order: by layer, and within a layer R, G, B, (Y),
/// A, Z first (X, Y, Z first where a layer has X and Y or Z), then by name.
std::vector<std::string> openimageio_channel_order(const Imf::ChannelList& list) {
    struct Name {
        std::string full, layer, suffix;
        int special = 10000;
    };
    std::vector<Name> names;
    for (auto it = list.begin(); it != list.end(); ++it) {
        Name n{it.name(), "", it.name()};
        if (const auto dot = n.full.find_last_of('.'); dot != std::string::npos) {
            n.layer = n.full.substr(0, dot + 1);
            n.suffix = n.full.substr(dot + 1);
        }
        names.push_back(std::move(n));
    }
    std::sort(names.begin(), names.end(),
              [](const Name& a, const Name& b) { return a.layer < b.layer; });
    static const char* const kUsual[] = {"R",    "Red",  "G",  "Green", "B",     "Blue", "Y",
                                         "real", "imag", "A",  "Alpha", "AR",    "RA",   "AG",
                                         "GA",   "AB",   "BA", "Z",     "Depth", "Zback"};
    static const char* const kXyz[] = {"R",  "Red", "G",    "Green", "B",  "Blue",  "X",
                                       "Y",  "Z",   "real", "imag",  "A",  "Alpha", "AR",
                                       "RA", "AG",  "GA",   "AB",    "BA", "Depth", "Zback"};
    for (auto begin = names.begin(); begin != names.end();) {
        auto end = begin + 1;
        while (end != names.end() && end->layer == begin->layer) ++end;
        const auto has = [&](const char* s) {
            return std::any_of(begin, end, [&](const Name& n) { return iequals(n.suffix, s); });
        };
        const bool xyz = has("X") && (has("Y") || has("Z"));
        for (auto n = begin; n != end; ++n) {
            const auto& table = xyz ? kXyz : kUsual;
            const int count = xyz ? int(std::size(kXyz)) : int(std::size(kUsual));
            for (int i = 0; i < count; ++i)
                if (iequals(n->suffix, table[i])) {
                    n->special = i;
                    break;
                }
        }
        std::sort(begin, end, [](const Name& a, const Name& b) {
            if (a.layer != b.layer) return a.layer < b.layer;
            if (a.special != b.special) return a.special < b.special;
            return a.suffix < b.suffix;
        });
        begin = end;
    }
    std::vector<std::string> out;
    for (auto& n : names) out.push_back(std::move(n.full));
    return out;
}

void start_exr_threads() {
    // OpenImageIO runs OpenEXR with one thread per core; so do we.
    static std::once_flag once;
    std::call_once(once, [] {
        Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency())));
    });
}

class ExrReader : public Reader {
  public:
    /// Null when the file needs OpenImageIO (uint channels, subsampling).
    static std::unique_ptr<ExrReader> open(const std::filesystem::path& file,
                                           std::string_view bytes, bool in_memory) {
        start_exr_threads();
        auto r = std::make_unique<ExrReader>();
        if (in_memory) {
            r->m_stream = std::make_unique<MemoryIStream>(bytes, file.string());
            r->m_file = std::make_unique<Imf::InputFile>(*r->m_stream, Imf::globalThreadCount());
        } else {
            r->m_file = std::make_unique<Imf::InputFile>(file.c_str(), Imf::globalThreadCount());
        }
        const Imf::Header& h = r->m_file->header();
        bool any_float = false;
        for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
            const Imf::Channel& c = it.channel();
            if (c.type == Imf::UINT || c.xSampling != 1 || c.ySampling != 1) return nullptr;
            any_float |= c.type == Imf::FLOAT;
        }
        if (h.channels().begin() == h.channels().end()) return nullptr;
        Header& out = r->m_header;
        out.format = "openexr";
        const Imath::Box2i dw = h.dataWindow(), disp = h.displayWindow();
        out.x = dw.min.x, out.y = dw.min.y;
        out.width = dw.max.x - dw.min.x + 1, out.height = dw.max.y - dw.min.y + 1;
        out.full_width = disp.max.x - disp.min.x + 1;
        out.full_height = disp.max.y - disp.min.y + 1;
        out.channels = openimageio_channel_order(h.channels());
        out.pixel_type = any_float ? "float" : "half";
        out.floating_point = true;
        out.colorspace = "Linear";  // OpenImageIO: EXR is linear unless it says otherwise
        for (auto it = h.begin(); it != h.end(); ++it) {
            if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                if (s->value().empty()) continue;
                if (std::strcmp(it.name(), "oiio:ColorSpace") == 0) out.colorspace = s->value();
                out.strings.emplace_back(it.name(), s->value());
            } else if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&it.attribute())) {
                out.floats.emplace_back(it.name(), f->value());
            }
        }
        r->m_data_window = dw;
        return r;
    }
    bool through_openimageio() const override { return false; }
    bool read_into(int first, int count, float* out, std::string& error) override {
        try {
            Imf::FrameBuffer fb;
            const std::size_t xs = sizeof(float) * std::size_t(count);
            const std::size_t ys = xs * std::size_t(m_header.width);
            for (int k = 0; k < count; ++k)
                fb.insert(m_header.channels[std::size_t(first + k)],
                          Imf::Slice::Make(Imf::FLOAT, out + k, m_data_window, xs, ys));
            m_file->setFrameBuffer(fb);
            m_file->readPixels(m_data_window.min.y, m_data_window.max.y);
            return true;
        } catch (const std::exception& e) {
            error = e.what();
            return false;
        }
    }

  private:
    std::unique_ptr<MemoryIStream> m_stream;
    std::unique_ptr<Imf::InputFile> m_file;
    Imath::Box2i m_data_window;
};

// ------------------------------------------------------------- PNG reading

/// libpng reports errors through this (then longjmps back to the setjmp of
/// the calling function; C++ exceptions must not unwind through libpng).
struct PngState {
    std::string_view bytes;
    std::size_t pos = 0;
    std::string error;
    std::string* out = nullptr;  ///< for writing
};

[[noreturn]] void png_error_handler(png_structp png, png_const_charp message) {
    auto* state = static_cast<PngState*>(png_get_error_ptr(png));
    state->error = message ? message : "libpng error";
    png_longjmp(png, 1);
}

void png_warning_handler(png_structp, png_const_charp) {}  // as OpenImageIO: ignored

void png_read_bytes(png_structp png, png_bytep data, png_size_t n) {
    auto* state = static_cast<PngState*>(png_get_io_ptr(png));
    if (n > state->bytes.size() - state->pos) png_error(png, "unexpected end of file");
    std::memcpy(data, state->bytes.data() + state->pos, n);
    state->pos += n;
}

class PngReader : public Reader {
  public:
    ~PngReader() override { png_destroy_read_struct(&m_png, &m_info, nullptr); }

    static std::unique_ptr<PngReader> open(std::string owned, std::string_view bytes,
                                           const std::string& name) {
        auto r = std::make_unique<PngReader>();
        r->m_owned = std::move(owned);
        r->m_state.bytes = r->m_owned.empty() ? bytes : std::string_view(r->m_owned);
        if (!r->read_header())
            throw Error(ErrorKind::io, fmt::format("{}: cannot read: {}", name, r->m_state.error));
        return r;
    }
    bool through_openimageio() const override { return false; }
    bool read_into(int first, int count, float* out, std::string& error) override {
        if (m_pixels.empty() && !decode()) {
            error = m_state.error;
            return false;
        }
        const std::size_t n = std::size_t(m_header.width) * std::size_t(m_header.height);
        const std::size_t nc = m_header.channels.size();
        if (m_bit_depth == 16) {
            const float scale = 1.0f / 65535.0f;
            const auto* v = reinterpret_cast<const std::uint16_t*>(m_pixels.data());
            for (std::size_t p = 0; p < n; ++p)
                for (int k = 0; k < count; ++k)
                    out[p * std::size_t(count) + std::size_t(k)] =
                        float(v[p * nc + std::size_t(first + k)]) * scale;
        } else {
            const float scale = 1.0f / 255.0f;
            const auto* v = m_pixels.data();
            for (std::size_t p = 0; p < n; ++p)
                for (int k = 0; k < count; ++k)
                    out[p * std::size_t(count) + std::size_t(k)] =
                        float(v[p * nc + std::size_t(first + k)]) * scale;
        }
        return true;
    }

  private:
    bool read_header() {
        m_png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &m_state, png_error_handler,
                                       png_warning_handler);
        if (!m_png) return fail("cannot create the PNG reader");
        m_info = png_create_info_struct(m_png);
        if (!m_info) return fail("cannot create the PNG reader");
        png_textp text = nullptr;
        int texts = 0, srgb_intent = 0;
        double gamma = 0.0;
        png_uint_32 width = 0, height = 0;
        int color_type = 0;
        if (setjmp(png_jmpbuf(m_png))) return false;
        png_set_read_fn(m_png, &m_state, png_read_bytes);
        png_read_info(m_png, m_info);
        // As OpenImageIO: 1-, 2-, 4-bit to 8, palettes to RGB, tRNS to alpha,
        // 16-bit values in the machine's byte order.
        png_set_expand(m_png);
        png_set_swap(m_png);
        png_read_update_info(m_png, m_info);
        png_get_IHDR(m_png, m_info, &width, &height, &m_bit_depth, &color_type, nullptr, nullptr,
                     nullptr);
        const int channels = png_get_channels(m_png, m_info);
        if (png_get_sRGB(m_png, m_info, &srgb_intent)) {
            m_header.colorspace = "sRGB";
        } else if (png_get_gAMA(m_png, m_info, &gamma) && gamma > 0.0) {
            float g = float(1.0 / gamma);
            g = std::roundf(float(100.0 * g)) / 100.0f;  // OpenImageIO: 2.2, not 2.19998
            m_header.gamma = g;
            m_header.colorspace = g == 1.0f ? "Linear" : fmt::format("Gamma{:.2g}", g);
        } else {
            m_header.colorspace = "sRGB";  // OpenImageIO: no tag means sRGB
        }
        texts = png_get_text(m_png, m_info, &text, nullptr);
        for (int i = 0; i < texts; ++i)
            m_header.strings.emplace_back(text[i].key, text[i].text ? text[i].text : "");
        m_header.x = png_get_x_offset_pixels(m_png, m_info);
        m_header.y = png_get_y_offset_pixels(m_png, m_info);
        m_header.format = "png";
        m_header.width = m_header.full_width = int(width);
        m_header.height = m_header.full_height = int(height);
        m_header.pixel_type = m_bit_depth == 16 ? "uint16" : "uint8";
        static const char* const kNames[4][4] = {
            {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
        for (int c = 0; c < channels && channels <= 4; ++c)
            m_header.channels.emplace_back(kNames[channels - 1][c]);
        if (channels < 1 || channels > 4) return fail("unexpected channel count");
        return true;
    }

    bool decode() {
        const std::size_t row = png_get_rowbytes(m_png, m_info);
        m_pixels.assign(row * std::size_t(m_header.height), 0);
        std::vector<png_bytep> rows(std::size_t(m_header.height));
        for (std::size_t j = 0; j < rows.size(); ++j) rows[j] = m_pixels.data() + j * row;
        if (setjmp(png_jmpbuf(m_png))) return false;
        png_read_image(m_png, rows.data());
        png_read_end(m_png, nullptr);
        const int nc = int(m_header.channels.size());
        if (nc == 2 || nc == 4) {
            if (m_bit_depth == 16)
                associate(reinterpret_cast<std::uint16_t*>(m_pixels.data()), nc);
            else
                associate(m_pixels.data(), nc);
        }
        return true;
    }

    /// OpenImageIO premultiplies a PNG's (unassociated) alpha, so do we, with
    /// its arithmetic.
    template <class T>
    void associate(T* data, int channels) {
        const std::size_t n = std::size_t(m_header.width) * std::size_t(m_header.height);
        const int a = channels - 1;
        const T max = std::numeric_limits<T>::max();
        const float gamma = m_header.gamma > 0.0f ? m_header.gamma : 1.0f;
        for (std::size_t p = 0; p < n; ++p, data += channels) {
            if (gamma == 1.0f) {
                for (int c = 0; c < a; ++c) {
                    const unsigned int f = data[c];
                    data[c] = T((f * data[a]) / max);
                }
            } else {
                const float inv_max = float(1.0 / max);
                const float alpha = std::pow(data[a] * inv_max, gamma);
                for (int c = 0; c < a; ++c) data[c] = static_cast<T>(data[c] * alpha);
            }
        }
    }

    bool fail(const char* why) {
        m_state.error = why;
        return false;
    }

    std::string m_owned;
    PngState m_state;
    png_structp m_png = nullptr;
    png_infop m_info = nullptr;
    int m_bit_depth = 8;
    std::vector<std::uint8_t> m_pixels;
};

// --------------------------------------------------- dispatch on the bytes

constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
constexpr unsigned char kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

enum class Kind { exr, png, other };

Kind kind_of(std::string_view head) {
    if (head.size() >= 8 && std::memcmp(head.data(), kPngMagic, 8) == 0) return Kind::png;
    if (head.size() >= 8 && std::memcmp(head.data(), kExrMagic, 4) == 0) {
        // The version field's flags: tiled (0x200), deep (0x800) and
        // multi-part (0x1000) files go to OpenImageIO.
        const unsigned flags = (unsigned char)head[5] | ((unsigned char)head[6] << 8);
        return (flags & (0x02 | 0x08 | 0x10)) ? Kind::other : Kind::exr;
    }
    return Kind::other;
}

std::unique_ptr<Reader> open_with_plugin(const std::filesystem::path& file, const void* bytes,
                                         std::size_t size) {
    const plugin::Api& api = require_plugin(file.string(), "read");
    std::string error;
    Reader* r = api.open(file.c_str(), bytes, size, &error);
    if (!r) {
        if (error.empty()) error = "not an image OpenImageIO can read";
        throw Error(ErrorKind::io, fmt::format("{}: cannot read: {}", file.string(), error));
    }
    return std::unique_ptr<Reader>(r);
}

std::string exr_error(const std::filesystem::path& file, const std::exception& e) {
    return fmt::format("{}: cannot read: {}", file.string(), e.what());
}

// ------------------------------------------------------------ EXR writing

class MemoryOStream : public Imf::OStream {
  public:
    explicit MemoryOStream(std::string& out) : Imf::OStream("memory"), m_out(out) {}
    void write(const char c[], int n) override {
        if (m_pos + std::size_t(n) > m_out.size()) m_out.resize(m_pos + std::size_t(n));
        std::memcpy(m_out.data() + m_pos, c, std::size_t(n));
        m_pos += std::size_t(n);
    }
    uint64_t tellp() override { return m_pos; }
    void seekp(uint64_t pos) override { m_pos = std::size_t(pos); }

  private:
    std::string& m_out;
    std::size_t m_pos = 0;
};

Imf::Compression exr_compression(const std::string& name, const std::filesystem::path& file) {
    static const std::pair<const char*, Imf::Compression> kNames[] = {
        {"zip", Imf::ZIP_COMPRESSION},   {"none", Imf::NO_COMPRESSION},
        {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
        {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
        {"b44", Imf::B44_COMPRESSION},   {"b44a", Imf::B44A_COMPRESSION},
        {"dwaa", Imf::DWAA_COMPRESSION}, {"dwab", Imf::DWAB_COMPRESSION}};
    for (const auto& [n, c] : kNames)
        if (iequals(name, n)) return c;
    throw Error(ErrorKind::io,
                fmt::format("{}: unknown OpenEXR compression '{}'", file.string(), name));
}

/// OpenImageIO's capDate: local time, "YYYY:MM:DD HH:MM:SS".
std::string capture_date() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    return fmt::format("{:4d}:{:02d}:{:02d} {:02d}:{:02d}:{:02d}", tm.tm_year + 1900, tm.tm_mon + 1,
                       tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec);
}

std::string encode_exr(const WriteSpec& spec, const float* data,
                       const std::filesystem::path& file) {
    start_exr_threads();
    const Imath::Box2i window(Imath::V2i(0, 0), Imath::V2i(spec.width - 1, spec.height - 1));
    Imf::Header header(window, window);
    for (const auto& name : spec.channels)
        header.channels().insert(name, Imf::Channel(Imf::FLOAT, 1, 1, false));
    header.compression() = exr_compression(spec.compression, file);
    if (header.compression() == Imf::ZIP_COMPRESSION ||
        header.compression() == Imf::ZIPS_COMPRESSION)
        header.zipCompressionLevel() = 4;  // OpenImageIO's default
    header.insert("capDate", Imf::StringAttribute(capture_date()));
    for (const auto& [name, value] : spec.attributes) {
        if (name.rfind("oiio:", 0) == 0) continue;  // OpenImageIO drops these for EXR
        if (const auto* s = std::get_if<std::string>(&value))
            header.insert(name, Imf::StringAttribute(*s));
        else
            header.insert(name, Imf::FloatAttribute(std::get<float>(value)));
    }
    std::string bytes;
    MemoryOStream stream(bytes);
    {
        Imf::OutputFile out(stream, header, Imf::globalThreadCount());
        Imf::FrameBuffer fb;
        const std::size_t xs = sizeof(float) * spec.channels.size();
        const std::size_t ys = xs * std::size_t(spec.width);
        for (std::size_t c = 0; c < spec.channels.size(); ++c)
            fb.insert(spec.channels[c],
                      Imf::Slice(Imf::FLOAT, (char*)(data + c), xs, ys));  // NOLINT
        out.setFrameBuffer(fb);
        out.writePixels(spec.height);
    }
    return bytes;
}

// ------------------------------------------------------------ PNG writing

void png_write_bytes(png_structp png, png_bytep data, png_size_t n) {
    auto* state = static_cast<PngState*>(png_get_io_ptr(png));
    state->out->append(reinterpret_cast<const char*>(data), n);
}

void png_flush(png_structp) {}

/// The libpng calls of OpenImageIO 2.4's PNG writer, in its order, so that
/// the bytes are the same. False with state.error set on failure.
bool png_encode(png_structp png, png_infop info, const WriteSpec& spec, const std::uint8_t* data,
                int color_type, std::vector<png_text>& text, PngState& state) {
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_write_fn(png, &state, png_write_bytes, png_flush);
    png_set_compression_level(png, std::clamp(spec.png_level, 0, 9));
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
    png_set_filter(png, 0, PNG_NO_FILTERS);
    png_set_option(png, PNG_SKIP_sRGB_CHECK_PROFILE, PNG_OPTION_ON);
    png_set_IHDR(png, info, png_uint_32(spec.width), png_uint_32(spec.height), 8, color_type,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_oFFs(png, info, 0, 0, PNG_OFFSET_PIXEL);
    if (iequals(spec.colorspace, "Linear"))
        png_set_gAMA(png, info, 1.0);
    else if (iequals(spec.colorspace, "sRGB"))
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
    if (!text.empty()) png_set_text(png, info, text.data(), int(text.size()));
    png_write_info(png, info);
    png_set_packing(png);
    const std::size_t row = std::size_t(spec.width) * spec.channels.size();
    for (int j = 0; j < spec.height; ++j)
        png_write_row(png, const_cast<png_bytep>(data + std::size_t(j) * row));
    png_write_end(png, info);
    return true;
}

const std::string& extension_of(const std::filesystem::path& file, std::string& out) {
    out = lower(file.extension().string());
    return out;
}

}  // namespace

// ------------------------------------------------------------- public API

std::vector<float> Reader::read(int first, int count) {
    std::vector<float> out(std::size_t(m_header.width) * std::size_t(m_header.height) *
                           std::size_t(std::max(count, 0)));
    std::string error;
    if (first < 0 || count < 0 || first + count > int(m_header.channels.size()))
        throw Error(ErrorKind::io,
                    fmt::format("{}: channels {} to {} asked of an image with {}", m_name, first,
                                first + count - 1, m_header.channels.size()));
    if (!read_into(first, count, out.data(), error))
        throw Error(ErrorKind::io, fmt::format("{}: cannot read pixels: {}", m_name, error));
    return out;
}

std::unique_ptr<Reader> open(const std::filesystem::path& file) {
    std::string head(8, '\0');
    {
        std::ifstream in(file, std::ios::binary);
        if (!in)
            throw Error(ErrorKind::io,
                        fmt::format("{}: cannot read: {}", file.string(), std::strerror(errno)));
        in.read(head.data(), 8);
        head.resize(std::size_t(in.gcount()));
    }
    std::unique_ptr<Reader> r;
    try {
        switch (kind_of(head)) {
            case Kind::exr:
                r = ExrReader::open(file, {}, false);
                break;
            case Kind::png:
                // The checked reader: a failed read is an error naming the file,
                // not a truncated PNG (the caller has bounded the size).
                r = PngReader::open(read_regular_file(file, "PNG image",
                                                      std::numeric_limits<std::uintmax_t>::max()),
                                    {}, file.string());
                break;
            case Kind::other:
                break;
        }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(ErrorKind::io, exr_error(file, e));
    }
    if (!r) r = open_with_plugin(file, nullptr, 0);
    r->m_name = file.string();
    return r;
}

std::unique_ptr<Reader> open_memory(std::string_view bytes, const std::filesystem::path& name) {
    std::unique_ptr<Reader> r;
    try {
        switch (kind_of(bytes.substr(0, 8))) {
            case Kind::exr:
                r = ExrReader::open(name, bytes, true);
                break;
            case Kind::png:
                r = PngReader::open({}, bytes, name.string());
                break;
            case Kind::other:
                break;
        }
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(ErrorKind::io, exr_error(name, e));
    }
    if (!r) r = open_with_plugin(name, bytes.data(), bytes.size());
    r->m_name = name.string();
    return r;
}

std::string encode_png(const WriteSpec& spec, const std::uint8_t* data,
                       const std::filesystem::path& name) {
    const int nc = int(spec.channels.size());
    if (nc < 1 || nc > 4)
        throw Error(ErrorKind::io,
                    fmt::format("{}: a PNG holds 1 to 4 channels, not {}", name.string(), nc));
    if (spec.width < 1 || spec.height < 1)
        throw Error(ErrorKind::io, fmt::format("{}: cannot write a {}x{} PNG", name.string(),
                                               spec.width, spec.height));
    static const int kTypes[4] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                  PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
    std::string bytes;
    PngState state;
    state.out = &bytes;
    // OpenImageIO writes each string attribute, oiio:ColorSpace first, as tEXt.
    std::vector<std::pair<std::string, std::string>> strings;
    if (!spec.colorspace.empty()) strings.emplace_back("oiio:ColorSpace", spec.colorspace);
    for (const auto& [key, value] : spec.attributes)
        if (const auto* s = std::get_if<std::string>(&value)) strings.emplace_back(key, *s);
    std::vector<png_text> text(strings.size());
    for (std::size_t i = 0; i < strings.size(); ++i) {
        text[i].compression = PNG_TEXT_COMPRESSION_NONE;
        text[i].key = strings[i].first.data();
        text[i].text = strings[i].second.data();
    }
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, png_error_handler,
                                              png_warning_handler);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    const bool ok = info && png_encode(png, info, spec, data, kTypes[nc - 1], text, state);
    png_destroy_write_struct(&png, &info);
    if (!ok)
        throw Error(ErrorKind::io,
                    fmt::format("{}: cannot encode the PNG: {}", name.string(),
                                state.error.empty() ? "out of memory" : state.error));
    return bytes;
}

void write(const std::filesystem::path& file, const WriteSpec& spec, const void* data) {
    std::string ext;
    extension_of(file, ext);
    if (ext.empty() || ext == ".")
        throw Error(ErrorKind::io,
                    fmt::format("{}: no file extension to choose the image format by; name the "
                                "file .exr, .png or another extension OpenImageIO writes "
                                "(.tif, .hdr, .jpg, ...)",
                                file.string()));
    if (ext == ".png" && spec.channels.size() > 4)
        throw Error(ErrorKind::io, fmt::format("{}: a PNG holds 1 to 4 channels, not {}",
                                               file.string(), spec.channels.size()));
    if (ext == ".exr" && spec.type == PixelType::float32) {
        write_text_atomically(file, encode_exr(spec, static_cast<const float*>(data), file));
        return;
    }
    if (ext == ".png" && spec.type == PixelType::uint8) {
        write_text_atomically(file, encode_png(spec, static_cast<const std::uint8_t*>(data), file));
        return;
    }
    const plugin::Api& api = require_plugin(file.string(), "write");
    write_atomically(file, [&](const std::filesystem::path& tmp) {
        std::string error;
        if (!api.write(tmp.c_str(), &spec, data, &error)) {
            // OpenImageIO names the temporary file; the user knows only theirs.
            for (std::size_t at; (at = error.find(tmp.string())) != std::string::npos;)
                error.replace(at, tmp.string().size(), file.string());
            throw Error(ErrorKind::io, fmt::format("{}: cannot write: {}", file.string(), error));
        }
    });
}

bool openimageio_loaded() {
    return g_plugin_loaded;
}

std::vector<std::filesystem::path> plugin_candidates() {
    if (const char* env = std::getenv("SHADECHECK_OIIO_PLUGIN"); env && *env) return {env};
    std::vector<std::filesystem::path> out;
    const std::filesystem::path exe = executable_folder();
    if (!exe.empty()) {
        out.push_back(exe / "libshadecheck_oiio.so");
#ifdef SHADECHECK_OIIO_PLUGIN_INSTALL_DIR
        out.push_back(exe.parent_path() / SHADECHECK_OIIO_PLUGIN_INSTALL_DIR /
                      "libshadecheck_oiio.so");
#endif
    }
#ifdef SHADECHECK_OIIO_PLUGIN_BUILD_PATH
    out.emplace_back(SHADECHECK_OIIO_PLUGIN_BUILD_PATH);
#endif
    return out;
}

}  // namespace shadecheck::image_file
