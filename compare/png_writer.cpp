#include "compare/png_writer.h"

#include <string_view>

#include "util/atomic_write.h"
#include "util/error.h"
#include "util/image_file.h"

namespace shadecheck::compare {

void write_png(const std::filesystem::path& file, const Rgb8Image& image) {
    // Always a PNG, whatever the extension: encoded in memory (libpng, as
    // OpenImageIO writes one but at zlib level 1: a report writes hundreds of
    // these, and level 6 took about a tenth of a cold run's CPU time for
    // files a third smaller), then written with checked writes, so a full
    // disk is an error and not a truncated PNG.
    image_file::WriteSpec spec =
        image_file::rgb_spec(image.width, image.height, image_file::PixelType::uint8);
    spec.png_level = 1;
    write_text_atomically(file, image_file::encode_png(spec, image.rgb.data(), file));
}

}  // namespace shadecheck::compare
