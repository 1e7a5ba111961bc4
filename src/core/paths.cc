#include "quadstep/core/paths.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "quadstep/core/error.h"

namespace quadstep {

std::filesystem::path data_root() {
  if (const char* env = std::getenv("QUADSTEP_ROOT"); env != nullptr && *env != '\0') return env;
  return QUADSTEP_SOURCE_DIR;
}

std::filesystem::path data_path(const std::string& relative) { return data_root() / relative; }

std::filesystem::path temporary_name(const std::filesystem::path& path) {
  // (Appended piece by piece: `"." + std::string` trips GCC 12's false -Wrestrict.)
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp";
  name += std::to_string(getpid());
  return path.parent_path() / name;
}

void write_file_atomic(const std::filesystem::path& path, const std::string& contents) {
  const std::filesystem::path tmp = temporary_name(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw_input_error(path.string(), 0, "", "cannot be written");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    if (!out) throw_input_error(path.string(), 0, "", "write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace quadstep
