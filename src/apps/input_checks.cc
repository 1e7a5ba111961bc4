#include "apps/input_checks.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "quadstep/core/error.h"
#include "quadstep/core/input_limits.h"

namespace quadstep::apps {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// (Appended piece by piece: `"'" + std::string` trips GCC 12's false -Wrestrict.)
std::string quoted(const std::filesystem::path& p) {
  std::string q = "'";
  q += p.string();
  q += '\'';
  return q;
}

// Why `dir` cannot take a new file, or "" if it can.
std::string unwritable_reason(const std::filesystem::path& dir) {
  std::error_code ec;
  if (dir.empty()) return "is empty";
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec)) return "is a file, not a folder";
  } else {
    // The nearest ancestor that exists must be a folder we can create the rest in.
    std::filesystem::path a = dir;
    while (!a.empty() && !std::filesystem::exists(a, ec)) a = a.parent_path();
    if (a.empty()) a = ".";
    if (!std::filesystem::is_directory(a, ec))
      return "cannot be created: " + quoted(a) + " is a file, not a folder";
    const std::string why = unwritable_reason(a);
    return why.empty() ? "" : "cannot be created: " + quoted(a) + " " + why;
  }
  // A probe file: permissions, a read-only file system or a pseudo-file system all show here
  // (access(2) says yes to root on a read-only folder).
  const std::filesystem::path probe = dir / (".quadstep-write-probe." + std::to_string(getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return std::string("is not writable (") + std::strerror(errno) + ")";
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

}  // namespace

Config load_config(const std::string& dir, const std::vector<std::string>& sets) {
  Config cfg = dir.empty() ? Config::load_default() : Config::load_dir(dir);
  for (const auto& s : sets) cfg.set(s);
  install_input_limits(InputLimits::from_config(cfg));
  // The controller rate of the config, in the range --wbc-rate has, named where it came from
  // (eval::Scenario's own check names --wbc-rate, also for a value of --set or a file).
  cfg.get_in("sim.control_rate_hz", cfg.get_positive("run.limits.min_wbc_rate"),
             cfg.get_positive("run.limits.max_wbc_rate"));
  return cfg;
}

void require_writable_dir(const std::string& option, const std::filesystem::path& dir) {
  const std::string why = unwritable_reason(dir);
  if (!why.empty()) throw_input_error(option, 0, "", quoted(dir) + " " + why);
}

void require_writable_file(const std::string& option, const std::filesystem::path& file) {
  std::error_code ec;
  if (file.empty()) throw_input_error(option, 0, "", "is empty");
  if (std::filesystem::is_directory(file, ec))
    throw_input_error(option, 0, "", quoted(file) + " is a folder, not a file");
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  const std::string why = unwritable_reason(dir);
  if (!why.empty()) throw_input_error(option, 0, "", quoted(file) + ": its folder " + quoted(dir) + " " + why);
}

double require_in(const std::string& option, double v, double lo, double hi, bool lo_open,
                  const std::string& unit, const std::string& bound) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    throw_input_error(option, 0, "",
                      "must be a finite number in " + std::string(lo_open ? "(" : "[") + num(lo) +
                          ", " + num(hi) + "]" + (unit.empty() ? "" : " " + unit) + " (" + bound +
                          "), got " + num(v));
  return v;
}

void require_goal_on(const std::string& option, double x, const terrain::TerrainSpec& spec) {
  const terrain::Bounds& b = spec.bounds();
  if (!std::isfinite(x) || x < b.min_x || x > b.max_x)
    throw_input_error(option, 0, "",
                      "goal x " + num(x) + " is not on the terrain " + spec.name() + " (x " +
                          num(b.min_x) + " to " + num(b.max_x) + " m)");
}

void require_count(const std::string& option, std::size_t n, long max, const std::string& bound) {
  if (static_cast<long>(n) > max)
    throw_input_error(option, 0, "",
                      "names " + std::to_string(n) + ", at most " + std::to_string(max) + " (" +
                          bound + ")");
}

void require_jobs(const Config& cfg, int jobs) {
  const long max = cfg.get_int_in("run.limits.max_jobs", 1, 100'000);
  if (jobs < 1 || jobs > max)
    throw_input_error("--jobs", 0, "",
                      "must be in [1, " + std::to_string(max) + "] (run.limits.max_jobs), got " +
                          std::to_string(jobs));
}

}  // namespace quadstep::apps
