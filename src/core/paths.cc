#include "quadstep/core/paths.h"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include "quadstep/core/error.h"

namespace quadstep {
namespace {

// Set once, before main(), by a program built against the installed package.
std::atomic<const char*> g_installed_data_dir{nullptr};

bool has_data(const std::filesystem::path& dir) {
  std::error_code ec;
  return !dir.empty() && std::filesystem::is_directory(dir / "config", ec);
}

// <folder of the executable>/<bin to data>, e.g. P/bin/../share/quadstep; empty if
// /proc/self/exe cannot be read.
const std::filesystem::path& beside_executable() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec || exe.empty()) return std::filesystem::path();
    return (exe.parent_path() / QUADSTEP_BIN_TO_DATA).lexically_normal();
  }();
  return dir;
}

}  // namespace

void register_installed_data_dir(const char* dir) noexcept {
  const char* none = nullptr;
  g_installed_data_dir.compare_exchange_strong(none, dir);
}

// The rule is in paths.h.
std::filesystem::path data_root() {
  if (const char* env = std::getenv("QUADSTEP_ROOT"); env != nullptr && *env != '\0') return env;
  if (const char* installed = g_installed_data_dir.load(); installed && has_data(installed))
    return installed;
  if (has_data(beside_executable())) return beside_executable();
  if (has_data(QUADSTEP_SOURCE_DIR)) return QUADSTEP_SOURCE_DIR;
  if (has_data(QUADSTEP_CONFIGURED_DATA_DIR)) return QUADSTEP_CONFIGURED_DATA_DIR;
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
  // On any failure the temporary file goes and nothing is left half-written: the write, the
  // flush and the close are all checked (a full disk shows at the flush or the close, after the
  // stream accepted every byte), then the rename.
  auto fail = [&](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw_input_error(path.string(), 0, "", why);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail("cannot be written");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    if (!out) fail("write failed");
    out.flush();
    if (!out) fail("write failed (flush)");
    out.close();
    if (out.fail()) fail("write failed (close)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("cannot be renamed into place: " + ec.message());
}

}  // namespace quadstep
