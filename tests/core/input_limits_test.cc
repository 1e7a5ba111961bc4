// Input files are read with a size limit (config/run.yaml limits.file_bytes): a file at the limit
// whole, a larger one or an endless device rejected without reading on, a folder named as one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "quadstep/core/error.h"
#include "quadstep/core/input_limits.h"

namespace {

using quadstep::InputError;

std::string error_of(const std::filesystem::path& p) {
  try {
    quadstep::read_input_file(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(InputLimits, FilesAreReadUpToTheLimitAndNoFurther) {
  // The default config's limits load and are sane.
  const quadstep::InputLimits defaults = quadstep::input_limits();
  EXPECT_GE(defaults.file_bytes, 1024);
  quadstep::InputLimits small = defaults;
  small.file_bytes = 100'000;  // more than the 64 kB chunk: the limit is not a chunk multiple
  quadstep::install_input_limits(small);

  const auto dir =
      std::filesystem::temp_directory_path() / ("quadstep_limits_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string at_limit(100'000, 'x');
  std::ofstream(dir / "at.yaml") << at_limit;
  std::ofstream(dir / "over.yaml") << at_limit << 'y';
  EXPECT_EQ(quadstep::read_input_file(dir / "at.yaml"), at_limit);
  EXPECT_NE(error_of(dir / "over.yaml").find("is larger than 100000 bytes"), std::string::npos);
  EXPECT_NE(error_of("/dev/zero").find("/dev/zero: is larger than"), std::string::npos);
  EXPECT_NE(error_of(dir).find("is a folder"), std::string::npos);
  EXPECT_NE(error_of(dir / "missing.yaml").find("cannot be read"), std::string::npos);

  quadstep::install_input_limits(defaults);
  EXPECT_EQ(quadstep::input_limits().file_bytes, defaults.file_bytes);
  std::filesystem::remove_all(dir);
}

}  // namespace
