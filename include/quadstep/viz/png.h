#pragma once
// PNG files for Images. Writing goes through a temporary name in the same folder and a rename
// (DESIGN.md "Outputs of a run"), so a failed run never leaves a half-written picture.
#include <filesystem>
#include <string>

#include "quadstep/viz/image.h"

namespace quadstep::viz {

// The PNG bytes of `img` (stb_image_write). Throws std::runtime_error on an empty image.
std::string encode_png(const Image& img);
// Writes `img` to `path` atomically. Throws quadstep::InputError naming the file when it cannot
// be written (missing folder, no permission); no temporary file is left behind.
void write_png(const std::filesystem::path& path, const Image& img);
// Reads a PNG (or any format stb_image knows) as RGB. Throws quadstep::InputError naming the file.
Image read_png(const std::filesystem::path& path);

}  // namespace quadstep::viz
