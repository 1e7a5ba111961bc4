#include "quadstep/core/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "quadstep/core/math.h"

namespace quadstep {
namespace {

std::filesystem::path make_config_dir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("quadstep_config_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "wbc.yaml") << "gains:\n  kp: 100.0  # test\n  list: [1, 2, 3]\nname: x\n";
  return dir;
}

TEST(Config, ReadsNestedValues) {
  const Config cfg = Config::load_dir(make_config_dir());
  EXPECT_DOUBLE_EQ(cfg.get<double>("wbc.gains.kp"), 100.0);
  EXPECT_EQ(cfg.get_list("wbc.gains.list", 3).size(), 3u);
  EXPECT_TRUE(cfg.has("wbc.name"));
  EXPECT_FALSE(cfg.has("wbc.gains.kd"));
}

TEST(Config, MissingKeyNamesFileAndField) {
  const Config cfg = Config::load_dir(make_config_dir());
  try {
    cfg.get<double>("wbc.gains.kd");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wbc.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("wbc.gains.kd"), std::string::npos);
  }
}

TEST(Config, SetOverridesOnlyExistingKeysWithTheRightKind) {
  Config cfg = Config::load_dir(make_config_dir());
  cfg.set("wbc.gains.kp=250");
  EXPECT_DOUBLE_EQ(cfg.get<double>("wbc.gains.kp"), 250.0);
  EXPECT_THROW(cfg.set("wbc.gains.kq=1"), InputError);
  EXPECT_THROW(cfg.set("wbc.gains.kp=fast"), InputError);
  EXPECT_THROW(cfg.set("wbc.gains.list=3"), InputError);
  EXPECT_THROW(cfg.set("nonsense"), InputError);
  EXPECT_THROW(cfg.get_list("wbc.gains.list", 4), InputError);
}

// The message of the InputError `f` throws ("" if none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, NonFiniteNumbersAreRejectedNamingWhereTheyCameFrom) {
  Config cfg = Config::load_dir(make_config_dir());
  // From an override: rejected when set (also for a key no command reads), the message naming
  // the --set assignment, not the file.
  std::string m = error_of([&] { cfg.set("wbc.gains.kp=.nan"); });
  EXPECT_NE(m.find("--set wbc.gains.kp=.nan"), std::string::npos) << m;
  EXPECT_NE(m.find("finite"), std::string::npos) << m;
  EXPECT_EQ(m.find("wbc.yaml"), std::string::npos) << m;
  EXPECT_NE(error_of([&] { cfg.set("wbc.gains.kp=.inf"); }).find("finite"), std::string::npos);
  EXPECT_NE(error_of([&] { cfg.set("wbc.gains.kp=-.inf"); }).find("finite"), std::string::npos);
  EXPECT_NE(error_of([&] { cfg.set("wbc.gains.list=[1, .nan, 3]"); })
                .find("--set wbc.gains.list=[1, .nan, 3]"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(cfg.get<double>("wbc.gains.kp"), 100.0);  // a rejected override changes nothing
  // From a file: the file and the line.
  const auto dir = make_config_dir();
  std::ofstream(dir / "wbc.yaml") << "gains:\n  kp: .nan\n";
  const Config from_file = Config::load_dir(dir);
  m = error_of([&] { from_file.get<double>("wbc.gains.kp"); });
  EXPECT_NE(m.find("wbc.yaml:2"), std::string::npos) << m;
}

TEST(Config, BoundedValuesAreCheckedAgainstTheirRange) {
  Config cfg = Config::load_dir(make_config_dir());
  EXPECT_EQ(cfg.get_int_in("wbc.gains.kp", 1, 1000), 100);
  EXPECT_NE(error_of([&] { cfg.get_int_in("wbc.gains.kp", 1, 10); }).find("must be in [1, 10]"),
            std::string::npos);
  cfg.set("wbc.gains.kp=2.5");
  EXPECT_NE(error_of([&] { cfg.get_int_in("wbc.gains.kp", 1, 10); }).find("whole number"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(cfg.get_in("wbc.gains.kp", 0.0, 3.0), 2.5);
  EXPECT_NE(error_of([&] { cfg.get_in("wbc.gains.kp", 3.0, 4.0); }).find("--set wbc.gains.kp=2.5"),
            std::string::npos);
}

TEST(Config, ARepeatedKeyIsAnErrorNamingFileAndLine) {
  const auto dir = make_config_dir();
  std::ofstream(dir / "wbc.yaml") << "gains:\n  kp: 1\n  kd: 2\n  kp: 3\n";
  const std::string m = error_of([&] { Config::load_dir(dir); });
  EXPECT_NE(m.find("wbc.yaml:4"), std::string::npos) << m;
  EXPECT_NE(m.find("kp"), std::string::npos) << m;
  EXPECT_NE(m.find("twice"), std::string::npos) << m;
  // And in an override's value.
  std::ofstream(dir / "wbc.yaml") << "gains:\n  kp: 1\n  map: {a: 1}\n";
  Config cfg = Config::load_dir(dir);
  EXPECT_THROW(cfg.set("wbc.gains.map={a: 1, a: 2}"), InputError);
}

TEST(Config, TheShippedConfigLoadsWithoutARepeatedKey) {
  // Loading checks every file for repeated keys (and throws on one).
  EXPECT_NO_THROW(Config::load_default());
}

TEST(Math, RpyRoundTrip) {
  const Vec3 rpy(0.1, -0.2, 0.3);
  EXPECT_TRUE(matrix_to_rpy(rpy_to_matrix(rpy)).isApprox(rpy, 1e-12));
  const Mat3 R = rpy_to_matrix(rpy);
  EXPECT_NEAR(rotation_vector(R).norm(), Eigen::AngleAxisd(R).angle(), 1e-12);
  EXPECT_TRUE((skew(Vec3(1, 2, 3)) * Vec3(4, 5, 6)).isApprox(Vec3(1, 2, 3).cross(Vec3(4, 5, 6))));
}

}  // namespace
}  // namespace quadstep
