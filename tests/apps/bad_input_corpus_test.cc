// The bad-input corpus (issue 26 item 7): every case of tests/data/bad_inputs.tsv launches the
// quadstep binary as a user would and must exit with its code; a bad input (code 2) answers with
// exactly one line on stderr that holds the case's fragment, which names where the value came
// from (the option, `--set key=value` or file:line), and leaves nothing in the case's --out
// folder; a valid one (code 0) prints no error and leaves no temporary file. Every bad case fails
// before any simulation, so the whole corpus runs in seconds (the cases run a few at a time).
// Four shards, round robin over the cases, so ctest runs them side by side. Under the sanitizers
// (the ASan+UBSan build of `make test`) every process costs ~0.2 s of start and leak check, and
// the whole corpus ~100 s of CPU: each shard there runs every third of its cases (each kind of
// input has several cases, so every check still runs under ASan; QUADSTEP_CORPUS_ALL=1 runs them
// all, docs/hardening.md), the Release build all of them.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

struct Case {
  int line = 0;          // in the .tsv, for the messages
  int code = 0;          // the exit code expected
  std::string fragment;  // in the one line on stderr (code 2)
  std::string args;      // shell words after `quadstep`
};

std::vector<Case> load_corpus(const fs::path& file) {
  std::ifstream in(file);
  std::vector<Case> cases;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    const size_t a = line.find('\t'), b = line.find('\t', a + 1);
    if (a == std::string::npos || b == std::string::npos) {
      ADD_FAILURE() << file << ":" << n << ": not CODE<tab>FRAGMENT<tab>ARGS";
      continue;
    }
    cases.push_back({n, std::stoi(line.substr(0, a)), line.substr(a + 1, b - a - 1),
                     line.substr(b + 1)});
  }
  return cases;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `sh -c command`: its exit code (-1 if it did not exit).
int run_shell(const std::string& command) {
  const char* argv[] = {"sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawnp(&pid, "sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
    return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The files (not folders) under `dir`, none if it does not exist.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (!e.is_directory()) out.push_back(e.path().string());
  return out;
}

// A fragment names the origin: an option, a --set assignment, a file (path or .yaml), or the
// word that is not a command.
bool names_an_origin(const std::string& fragment) {
  return fragment.find("--") != std::string::npos || fragment.find(".yaml") != std::string::npos ||
         fragment.find('/') != std::string::npos ||
         fragment.find("is not a command") != std::string::npos;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_UNDEFINED__)
constexpr size_t kSanitizerStride = 3;  // under the sanitizers: every third case of a shard
#else
constexpr size_t kSanitizerStride = 1;
#endif
// QUADSTEP_CORPUS_ALL=1 runs every case under the sanitizers too (the once-per-change full run).
size_t stride() {
  const char* all = std::getenv("QUADSTEP_CORPUS_ALL");
  return all && std::string(all) == "1" ? 1 : kSanitizerStride;
}
constexpr int kShards = 4;

class BadInputCorpus : public ::testing::TestWithParam<int> {};

TEST_P(BadInputCorpus, EveryCaseExitsWithItsCodeAndOneLineNamingTheOrigin) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Case> all = load_corpus("tests/data/bad_inputs.tsv");
  ASSERT_GE(all.size(), 250u);
  // This shard's cases: round robin over the corpus.
  std::vector<Case> cases;
  for (size_t i = static_cast<size_t>(GetParam()); i < all.size(); i += kShards * stride())
    cases.push_back(all[i]);

  // The placeholders' files and folders.
  const fs::path tmp = fs::temp_directory_path() / ("quadstep_corpus_" + std::to_string(getpid()) +
                                                    "_" + std::to_string(GetParam()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  const fs::path file = tmp / "a_file";
  std::ofstream(file) << "not a folder\n";
  const fs::path big = tmp / "big.yaml";
  std::ofstream(big).close();
  fs::resize_file(big, 100u << 20);  // 100 MB, sparse
  // Permissions do not stop root: then a folder of /proc, where nothing can be created.
  fs::path ro = "/proc/self";
  if (geteuid() != 0) {
    ro = tmp / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  }
  auto expand = [&](const std::string& s, const fs::path& out) {
    std::string r = replace_all(s, "{OUT}", out.string());
    r = replace_all(r, "{FILE}", file.string());
    r = replace_all(r, "{RO}", ro.string());
    return replace_all(r, "{BIG}", big.string());
  };

  // Each case in its own process, a few at once; the verdicts are collected and reported here.
  std::vector<std::string> problems(cases.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < cases.size(); i = next++) {
      const Case& c = cases[i];
      const fs::path out = tmp / ("case" + std::to_string(c.line));
      const fs::path err = tmp / ("case" + std::to_string(c.line) + ".stderr");
      // A hung case is killed after 60 s (timeout's 124 then fails the exit code).
      const int code = run_shell("timeout -k 5 60 " + std::string(QUADSTEP_BIN) + " " +
                                 expand(c.args, out) + " >/dev/null 2>" + err.string());
      const std::string text = read_text(err);
      std::string& p = problems[i];
      if (code != c.code) p += "exit code " + std::to_string(code) + "; ";
      if (c.code == 2) {
        const std::string fragment = expand(c.fragment, out);
        if (std::count(text.begin(), text.end(), '\n') != 1 || text.empty() || text.back() != '\n' ||
            text.rfind("quadstep: ", 0) != 0)
          p += "stderr is not one line \"quadstep: ...\"; ";
        if (text.find(fragment) == std::string::npos) p += "no \"" + fragment + "\"; ";
        if (!names_an_origin(fragment)) p += "the fragment names no origin; ";
        for (const auto& f : files_under(out)) p += "left " + f + "; ";
      } else {
        if (text.find("quadstep:") != std::string::npos) p += "an error on stderr; ";
        for (const auto& f : files_under(out))
          if (f.find(".tmp") != std::string::npos || f.find("write-probe") != std::string::npos)
            p += "left " + f + "; ";
      }
      if (!p.empty()) p += "stderr: " + text;
    }
  };
  std::vector<std::thread> workers;
  const unsigned n = std::clamp(std::thread::hardware_concurrency() * 2, 2u, 8u);
  for (unsigned k = 0; k < n; ++k) workers.emplace_back(work);
  for (auto& w : workers) w.join();

  // Nothing written into the placeholders' folder and file either.
  if (ro != "/proc/self") {
    EXPECT_TRUE(files_under(ro).empty());
  }
  EXPECT_EQ(read_text(file), "not a folder\n");
  for (size_t i = 0; i < cases.size(); ++i)
    EXPECT_TRUE(problems[i].empty()) << "tests/data/bad_inputs.tsv:" << cases[i].line << ": `quadstep "
                                     << cases[i].args << "`: " << problems[i];
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("shard %d of %d: %zu of the %zu cases in %.1f s, %u at once\n", GetParam() + 1,
              kShards, cases.size(), all.size(), wall, n);
  if (ro != "/proc/self") fs::permissions(ro, fs::perms::owner_all);
  fs::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(Shards, BadInputCorpus, ::testing::Range(0, kShards));

}  // namespace
