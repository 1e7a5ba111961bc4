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

TEST(Math, RpyRoundTrip) {
  const Vec3 rpy(0.1, -0.2, 0.3);
  EXPECT_TRUE(matrix_to_rpy(rpy_to_matrix(rpy)).isApprox(rpy, 1e-12));
  const Mat3 R = rpy_to_matrix(rpy);
  EXPECT_NEAR(rotation_vector(R).norm(), Eigen::AngleAxisd(R).angle(), 1e-12);
  EXPECT_TRUE((skew(Vec3(1, 2, 3)) * Vec3(4, 5, 6)).isApprox(Vec3(1, 2, 3).cross(Vec3(4, 5, 6))));
}

}  // namespace
}  // namespace quadstep
