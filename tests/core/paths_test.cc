// write_file_atomic: the file appears whole or not at all, and its temporary name never stays.
#include "quadstep/core/paths.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "quadstep/core/error.h"

namespace quadstep {
namespace {

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadstep_paths_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::size_t files_in(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

TEST(WriteFileAtomic, WritesTheWholeFile) {
  const auto dir = scratch("ok");
  write_file_atomic(dir / "a.txt", "hello\n");
  std::ifstream in(dir / "a.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "hello\n");
  EXPECT_EQ(files_in(dir), 1u);
  std::filesystem::remove_all(dir);
}

// A disk that fills up while writing (here: a file size limit of 4 KiB, the kernel's EFBIG)
// is an input error naming the file, and neither the file nor its temporary name is left.
TEST(WriteFileAtomic, AFullDiskLeavesNothingBehind) {
  const auto dir = scratch("full");
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomic(dir / "big.json", std::string(1 << 20, 'x'));
  } catch (const InputError& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find("big.json"), std::string::npos) << message;
  EXPECT_NE(message.find("write failed"), std::string::npos) << message;
  EXPECT_EQ(files_in(dir), 0u);
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomic, AnUnwritableFolderIsAnInputError) {
  EXPECT_THROW(write_file_atomic("/proc/quadstep_no_such_dir/x.json", "x"), InputError);
}

}  // namespace
}  // namespace quadstep
