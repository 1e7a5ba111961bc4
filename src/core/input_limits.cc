#include "quadstep/core/input_limits.h"

#include <fstream>
#include <memory>
#include <mutex>
#include <vector>

#include "quadstep/core/error.h"

namespace quadstep {
namespace {

std::mutex g_mutex;
std::unique_ptr<InputLimits> g_limits;

}  // namespace

InputLimits InputLimits::from_config(const Config& cfg) {
  // The ranges only keep the limits themselves sane (a limit of 1e300 would be no limit).
  InputLimits l;
  l.file_bytes = cfg.get_int_in("run.limits.file_bytes", 1024, 1L << 30);
  l.coordinate = cfg.get_in("run.limits.coordinate", 1.0, 1e4);
  l.element_size = cfg.get_in("run.limits.element_size", 0.1, 1e4);
  l.plan_area = cfg.get_in("run.limits.plan_area", 1.0, 1e5);
  l.heightfield_samples = cfg.get_int_in("run.limits.heightfield_samples", 4, 100'000'000);
  return l;
}

const InputLimits& input_limits() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (!g_limits) g_limits = std::make_unique<InputLimits>(InputLimits::from_config(Config::load_default()));
  return *g_limits;
}

void install_input_limits(const InputLimits& limits) {
  std::lock_guard<std::mutex> lock(g_mutex);
  // Replaced in place: a reference handed out earlier stays valid.
  if (g_limits)
    *g_limits = limits;
  else
    g_limits = std::make_unique<InputLimits>(limits);
}

std::string read_input_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw_input_error(path.string(), 0, "", "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path.string(), 0, "", "cannot be read");
  // Read in chunks until the end or one byte past the limit: a file at the limit is read
  // whole, a larger one (or an endless device such as /dev/zero) no further than the limit.
  const long limit = input_limits().file_bytes;
  std::string text;
  std::vector<char> chunk(1 << 16);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<size_t>(in.gcount()));
    if (static_cast<long>(text.size()) > limit)
      throw_input_error(path.string(), 0, "",
                        "is larger than " + std::to_string(limit) +
                            " bytes (run.limits.file_bytes in config/run.yaml)");
  }
  if (in.bad()) throw_input_error(path.string(), 0, "", "cannot be read");
  return text;
}

}  // namespace quadstep
