#include "quadstep/viz/png.h"

// libstb.so exports the implementations of both headers: include the declarations only.
#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <stdexcept>
#include <system_error>

#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"

namespace quadstep::viz {
namespace {

void append_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                             static_cast<std::size_t>(size));
}

}  // namespace

std::string encode_png(const Image& img) {
  if (img.empty()) throw std::runtime_error("encode_png: empty image");
  std::string out;
  const int ok = stbi_write_png_to_func(append_bytes, &out, img.width(), img.height(), 3,
                                        img.data().data(), img.width() * 3);
  if (ok == 0) throw std::runtime_error("encode_png: stb_image_write failed");
  return out;
}

void write_png(const std::filesystem::path& path, const Image& img) {
  const std::string bytes = encode_png(img);
  // The temporary name write_file_atomic uses: removed again if the write or rename fails.
  const std::filesystem::path tmp = temporary_name(path);
  std::error_code ec;
  try {
    write_file_atomic(path, bytes);
  } catch (const InputError&) {
    std::filesystem::remove(tmp, ec);
    throw;
  } catch (const std::filesystem::filesystem_error& e) {
    std::filesystem::remove(tmp, ec);
    throw_input_error(path.string(), 0, "",
                      std::string("cannot be written: ") + e.code().message());
  }
}

Image read_png(const std::filesystem::path& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(path.string().c_str(), &w, &h, &n, 3);
  if (px == nullptr) {
    const char* why = stbi_failure_reason();
    throw_input_error(
        path.string(), 0, "",
        std::string("cannot be read as an image") + (why ? std::string(": ") + why : ""));
  }
  Image img(w, h);
  std::copy(px, px + static_cast<std::size_t>(w) * h * 3, img.mutable_data());
  stbi_image_free(px);
  return img;
}

}  // namespace quadstep::viz
