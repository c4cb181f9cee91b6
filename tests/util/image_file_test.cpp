// util/image_file against OpenImageIO itself: the EXR and PNG that it writes
// are the bytes OpenImageIO wrote (less the EXR's capDate, the time of
// writing), and what it reads is what OpenImageIO reads, value for value
// (channel order, colour-space tags, integer-to-float conversion,
// premultiplied alpha). Other formats go through the plugin, which EXR and
// PNG never load.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "util/error.h"
#include "util/image_file.h"

using namespace shadecheck;
namespace fs = std::filesystem;
namespace imf = shadecheck::image_file;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path dir =
        fs::temp_directory_path() / ("shadecheck-image-file-test-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir / name;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

/// An EXR file's bytes less its capDate attribute (the header is a list of
/// name\0type\0size value, ended by an empty name).
std::string without_capdate(const std::string& exr, bool& had_capdate) {
    REQUIRE(exr.size() > 8);
    std::string out = exr.substr(0, 8);
    std::size_t pos = 8;
    had_capdate = false;
    while (true) {
        const std::size_t name_end = exr.find('\0', pos);
        REQUIRE(name_end != std::string::npos);
        const std::string name = exr.substr(pos, name_end - pos);
        if (name.empty()) {
            out += exr.substr(pos);
            return out;
        }
        const std::size_t type_end = exr.find('\0', name_end + 1);
        std::int32_t size = 0;
        std::memcpy(&size, exr.data() + type_end + 1, 4);
        const std::size_t end = type_end + 1 + 4 + std::size_t(size);
        if (name == "capDate")
            had_capdate = true;
        else
            out += exr.substr(pos, end - pos);
        pos = end;
    }
}

std::vector<float> noise(std::size_t n, float lo, float hi, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(lo, hi);
    std::vector<float> v(n);
    for (float& x : v) x = d(rng);
    return v;
}

void oiio_write(const fs::path& file, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                const void* data) {
    auto out = OIIO::ImageOutput::create(file.string());
    REQUIRE(out);
    REQUIRE(out->open(file.string(), spec));
    REQUIRE(out->write_image(type, data));
    REQUIRE(out->close());
}

/// Our reader and OpenImageIO's agree on the header and, bit for bit, on
/// every value.
void check_reads_as_openimageio(const fs::path& file) {
    INFO(file.string());
    auto ours = imf::open(file);
    auto theirs = OIIO::ImageInput::open(file.string());
    REQUIRE(theirs);
    const OIIO::ImageSpec& spec = theirs->spec();
    const imf::Header& h = ours->header();
    CHECK(!ours->through_openimageio());
    CHECK(h.format == theirs->format_name());
    CHECK(h.width == spec.width);
    CHECK(h.height == spec.height);
    CHECK(h.x == spec.x);
    CHECK(h.y == spec.y);
    CHECK(h.full_width == spec.full_width);
    CHECK(h.full_height == spec.full_height);
    CHECK(h.channels == spec.channelnames);
    CHECK(h.pixel_type == std::string(spec.format.c_str()));
    CHECK(h.floating_point == spec.format.is_floating_point());
    CHECK(h.colorspace == spec.get_string_attribute("oiio:ColorSpace"));
    CHECK(h.gamma == spec.get_float_attribute("oiio:Gamma", 0.0f));
    const int nc = spec.nchannels;
    std::vector<float> expected(std::size_t(spec.width) * std::size_t(spec.height) *
                                std::size_t(nc));
    REQUIRE(theirs->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, expected.data()));
    const std::vector<float> got = ours->read(0, nc);
    REQUIRE(got.size() == expected.size());
    CHECK(std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)) == 0);
    // A channel subset, as compare and the reference readers ask for.
    if (nc > 3) {
        std::vector<float> sub(std::size_t(spec.width) * std::size_t(spec.height) * 2);
        REQUIRE(theirs->read_image(0, 0, 1, 3, OIIO::TypeDesc::FLOAT, sub.data()));
        const std::vector<float> ours_sub = ours->read(1, 2);
        CHECK(std::memcmp(ours_sub.data(), sub.data(), sub.size() * sizeof(float)) == 0);
    }
}

}  // namespace

TEST_CASE("image_file: an EXR is written as OpenImageIO wrote it, byte for byte but the date") {
    const int w = 37, h = 23;
    const std::vector<std::string> names = {"R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "objectId"};
    std::vector<float> px = noise(std::size_t(w * h) * names.size(), -2.0f, 5.0f, 7);
    for (std::size_t p = 0; p < std::size_t(w * h); ++p) px[p * 8 + 7] = float(p % 5);
    imf::WriteSpec spec;
    spec.width = w, spec.height = h, spec.channels = names;
    spec.attributes = {{"shadecheck:scene", std::string("teapot")},
                       {"shadecheck:method", std::string("raster")},
                       {"shadecheck:render_seconds", 0.125f}};
    const fs::path ours = scratch("ours.exr"), theirs = scratch("theirs.exr");
    imf::write(ours, spec, px.data());
    OIIO::ImageSpec o(w, h, 8, OIIO::TypeDesc::FLOAT);
    o.channelnames = names;
    o.z_channel = 3;
    o.attribute("compression", "zip");
    o.attribute("shadecheck:scene", "teapot");
    o.attribute("shadecheck:method", "raster");
    o.attribute("shadecheck:render_seconds", 0.125f);
    oiio_write(theirs, o, OIIO::TypeDesc::FLOAT, px.data());
    bool ours_dated = false, theirs_dated = false;
    const std::string a = without_capdate(slurp(ours), ours_dated);
    const std::string b = without_capdate(slurp(theirs), theirs_dated);
    CHECK(ours_dated);
    CHECK(theirs_dated);
    CHECK(a.size() == b.size());
    CHECK(a == b);
    check_reads_as_openimageio(ours);
    CHECK(!imf::openimageio_loaded());
}

TEST_CASE("image_file: a PNG is encoded as OpenImageIO encoded it, byte for byte") {
    for (int nc = 1; nc <= 4; ++nc) {
        INFO(nc << " channels");
        const int w = 41, h = 17;
        std::vector<std::uint8_t> px(std::size_t(w * h * nc));
        for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint8_t((i * 37 + i / 7) & 255);
        imf::WriteSpec spec;
        spec.width = w, spec.height = h, spec.type = imf::PixelType::uint8;
        spec.colorspace = "sRGB";
        spec.compression.clear();
        const char* const all[] = {"R", "G", "B", "A"};
        for (int c = 0; c < nc; ++c) spec.channels.emplace_back(all[c]);
        const std::string ours = imf::encode_png(spec, px.data(), "x.png");
        std::vector<unsigned char> bytes;
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        auto out = OIIO::ImageOutput::create("png");
        OIIO::ImageSpec o(w, h, nc, OIIO::TypeDesc::UINT8);
        o.attribute("oiio:ColorSpace", "sRGB");
        o.attribute("oiio:UnassociatedAlpha", 1);  // alpha as given, as ours (an int: no tEXt)
        REQUIRE(out->set_ioproxy(&proxy));
        REQUIRE(out->open("x.png", o));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
        REQUIRE(out->close());
        CHECK(ours == std::string(bytes.begin(), bytes.end()));
    }
}

TEST_CASE("image_file: the RGB PNG of the callers matches OpenImageIO's, and reads back as it") {
    const int w = 64, h = 9;
    std::vector<std::uint8_t> px(std::size_t(w * h * 3));
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint8_t(i & 255);
    imf::WriteSpec spec;
    spec.width = w, spec.height = h, spec.type = imf::PixelType::uint8, spec.colorspace = "sRGB";
    spec.channels = {"R", "G", "B"};
    spec.compression.clear();
    const fs::path ours = scratch("ours.png"), theirs = scratch("theirs.png");
    imf::write(ours, spec, px.data());
    OIIO::ImageSpec o(w, h, 3, OIIO::TypeDesc::UINT8);
    o.attribute("oiio:ColorSpace", "sRGB");
    oiio_write(theirs, o, OIIO::TypeDesc::UINT8, px.data());
    CHECK(slurp(ours) == slurp(theirs));
    check_reads_as_openimageio(ours);
    CHECK(!imf::openimageio_loaded());
}

TEST_CASE("image_file: PNGs of every kind read as OpenImageIO reads them") {
    const int w = 19, h = 13;
    int k = 0;
    for (OIIO::TypeDesc type : {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16})
        for (int nc = 1; nc <= 4; ++nc)
            for (const char* cs : {"sRGB", "", "Gamma2.2", "Linear"}) {
                const fs::path file = scratch("kind" + std::to_string(k++) + ".png");
                OIIO::ImageSpec o(w, h, nc, type);
                if (*cs) o.attribute("oiio:ColorSpace", cs);
                o.attribute("oiio:UnassociatedAlpha", 1);  // store the alpha as given
                const std::vector<float> px = noise(std::size_t(w * h * nc), 0.0f, 1.0f, 11);
                oiio_write(file, o, OIIO::TypeDesc::FLOAT, px.data());
                check_reads_as_openimageio(file);
            }
    CHECK(!imf::openimageio_loaded());
}

TEST_CASE("image_file: EXRs read as OpenImageIO reads them: channel order, half, windows") {
    const int w = 21, h = 11;
    const std::vector<std::string> names = {"objectId", "Z", "N.Z", "N.X", "N.Y",   "A",
                                            "B",        "G", "R",   "P.x", "spec.R"};
    for (OIIO::TypeDesc type : {OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF}) {
        const fs::path file = scratch(std::string("order-") + type.c_str() + ".exr");
        OIIO::ImageSpec o(w, h, int(names.size()), type);
        o.channelnames = names;
        o.x = 3, o.y = -2, o.full_width = 40, o.full_height = 30;
        o.attribute("compression", "piz");
        const std::vector<float> px = noise(std::size_t(w * h) * names.size(), -3.0f, 3.0f, 5);
        oiio_write(file, o, OIIO::TypeDesc::FLOAT, px.data());
        check_reads_as_openimageio(file);
        // From memory too (the reference cache reads its entries so).
        const std::string bytes = slurp(file);
        auto mem = imf::open_memory(bytes, file);
        auto disk = imf::open(file);
        CHECK(mem->read(0, 3) == disk->read(0, 3));
    }
    // Half and float channels mixed: OpenImageIO calls the file float.
    const fs::path mixed = scratch("mixed.exr");
    OIIO::ImageSpec o(w, h, 4, OIIO::TypeDesc::FLOAT);
    o.channelformats = {OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::HALF,
                        OIIO::TypeDesc::FLOAT};
    const std::vector<float> px = noise(std::size_t(w * h * 4), 0.0f, 2.0f, 3);
    oiio_write(mixed, o, OIIO::TypeDesc::FLOAT, px.data());
    check_reads_as_openimageio(mixed);
    CHECK(!imf::openimageio_loaded());
}

TEST_CASE("image_file: other formats go through OpenImageIO, loaded only then") {
    const int w = 8, h = 6;
    const std::vector<float> px = noise(std::size_t(w * h * 3), 0.0f, 4.0f, 9);
    imf::WriteSpec spec;
    spec.width = w, spec.height = h, spec.channels = {"R", "G", "B"};
    CHECK(!imf::openimageio_loaded());
    for (const char* ext : {".tif", ".hdr"}) {
        INFO(ext);
        const fs::path file = scratch(std::string("other") + ext);
        imf::write(file, spec, px.data());
        CHECK(imf::openimageio_loaded());
        auto r = imf::open(file);
        CHECK(r->through_openimageio());
        CHECK(r->header().width == w);
        const std::vector<float> back = r->read(0, 3);
        REQUIRE(back.size() == px.size());
        // RGBE: 8 bits of mantissa under the pixel's largest channel's exponent.
        for (std::size_t i = 0; i < px.size(); ++i) {
            const float top = std::max({px[i / 3 * 3], px[i / 3 * 3 + 1], px[i / 3 * 3 + 2]});
            CHECK(std::abs(back[i] - px[i]) <= top / 64);
        }
    }
}

TEST_CASE("image_file: a tiled EXR goes through OpenImageIO and reads the same") {
    const fs::path file = scratch("tiled.exr");
    OIIO::ImageSpec o(20, 20, 3, OIIO::TypeDesc::HALF);
    o.tile_width = o.tile_height = 16;
    const std::vector<float> px = noise(20 * 20 * 3, 0.0f, 1.0f, 1);
    oiio_write(file, o, OIIO::TypeDesc::FLOAT, px.data());
    auto r = imf::open(file);
    CHECK(r->through_openimageio());
    CHECK(r->header().pixel_type == "half");
    CHECK(r->read(0, 3).size() == px.size());
}

TEST_CASE("image_file: plain errors: no extension, too many channels for PNG, damaged files") {
    imf::WriteSpec spec;
    spec.width = 2, spec.height = 2, spec.channels = {"R", "G", "B", "Z", "A"};
    const std::vector<float> px(20, 0.5f);
    REQUIRE_THROWS_WITH(
        imf::write(scratch("noext"), spec, px.data()),
        Catch::Contains("noext: no file extension") && Catch::Contains("name the file .exr"));
    REQUIRE_THROWS_WITH(imf::write(scratch("five.png"), spec, px.data()),
                        Catch::Contains("five.png: a PNG holds 1 to 4 channels, not 5"));
    CHECK(!fs::exists(scratch("five.png")));
    // A truncated EXR and a truncated PNG: Error{io} naming the file.
    spec.channels = {"R", "G", "B"};
    for (const char* name : {"cut.exr", "cut.png"}) {
        INFO(name);
        const fs::path whole = scratch(std::string("whole-") + name);
        if (std::string(name) == "cut.exr") {
            imf::write(whole, spec, px.data());
        } else {
            spec.type = imf::PixelType::uint8;
            const std::vector<std::uint8_t> b(12, 100);
            imf::write(whole, spec, b.data());
        }
        const std::string bytes = slurp(whole);
        const fs::path cut = scratch(name);
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() - 20);
        try {
            auto r = imf::open(cut);
            r->read(0, 3);
            FAIL("a truncated file read without error");
        } catch (const Error& e) {
            CHECK(e.kind() == ErrorKind::io);
            CHECK_THAT(e.what(), Catch::Contains(cut.string()));
        }
    }
    CHECK(!imf::openimageio_loaded());
}
