#pragma once
/// idiff's difference image (-o FILE): A − B per compared channel, or |A − B|
/// with `absolute` (-abs), times `scale` (-scale), as 32-bit float in any
/// format util/image_file writes (EXR directly, others through the OpenImageIO
/// plugin), chosen by the file's extension (formats that have no float store
/// the nearest type they have).
#include <filesystem>

#include "compare/image.h"

namespace shadecheck::compare {

struct DiffImageOptions {
    bool absolute = false;  ///< idiff -abs
    double scale = 1.0;     ///< idiff -scale
};

/// The difference values, width × height × channels, interleaved as in A.
std::vector<float> difference_values(const Image& a, const Image& b,
                                     const DiffImageOptions& options);

/// Writes the difference image atomically (util/atomic_write.h): nothing is
/// left behind on failure. Throws Error{io} naming `file` (never the
/// temporary name) when no format writes its extension, when the format
/// cannot hold the channels, or when writing fails.
void write_difference_image(const std::filesystem::path& file, const Image& a, const Image& b,
                            const DiffImageOptions& options);

}  // namespace shadecheck::compare
