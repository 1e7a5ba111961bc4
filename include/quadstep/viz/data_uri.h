#pragma once
// Pictures inside a self-contained HTML page: a PNG as a data: URI (RFC 2397), base64 (RFC 4648).
#include <string>
#include <string_view>

#include "quadstep/viz/image.h"

namespace quadstep::viz {

// RFC 4648 base64 with '=' padding.
std::string base64_encode(std::string_view bytes);
// "data:image/png;base64,..." of encode_png(img).
std::string png_data_uri(const Image& img);

}  // namespace quadstep::viz
