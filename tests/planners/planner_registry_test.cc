// The planners by name (planners/registry.h): the built-ins are there, a third planner registers
// and is built by name like them, and an unknown name is an input error that lists the choices.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/planners/registry.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep {
namespace {

// A planner that stands still: the smallest PlannerSource a user could write.
class StandStill final : public plan::PlannerSource {
 public:
  explicit StandStill(const planners::PlannerContext& c) : start_(c.start) {}
  void reference(const RobotState&, plan::Reference& ref) override {
    ref = plan::Reference{};
    ref.com_pos = start_.com;
  }
  bool finished(double t) const override { return t > 1.0; }
  const char* name() const override { return "stand_still"; }
  bool reached_goal() const override { return false; }
  const std::string& stop_reason() const override { return reason_; }
  const std::vector<double>& planning_seconds() const override { return seconds_; }
  const std::vector<plan::PlannedTouchdown>& planned_touchdowns() const override {
    return touchdowns_;
  }

 private:
  planners::CrawlStart start_;
  std::string reason_ = "stands still";
  std::vector<double> seconds_;
  std::vector<plan::PlannedTouchdown> touchdowns_;
};

TEST(PlannerRegistry, HasTheBuiltInPlanners) {
  EXPECT_TRUE(planners::has_planner("coupled"));
  EXPECT_TRUE(planners::has_planner("decoupled"));
  EXPECT_FALSE(planners::has_planner("scripted"));  // the WBC's test crawl is not a planner here
}

TEST(PlannerRegistry, BuildsTheBuiltInsAndARegisteredThirdByName) {
  const Config cfg = Config::load_default();
  robot::RobotModel model(data_path(cfg.get<std::string>("sim.robot_model")).string());
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  planners::PlannerContext ctx{cfg, model, flat, planners::CrawlStart{}, Vec2(0.5, 0.0), {}};

  const auto decoupled = planners::make_planner("decoupled", ctx);
  ASSERT_NE(decoupled, nullptr);
  EXPECT_STREQ(decoupled->name(), "decoupled");
  EXPECT_TRUE(decoupled->reached_goal());           // planned at construction, 0.5 m of flat
  EXPECT_EQ(decoupled->planning_seconds().size(), 1u);
  EXPECT_FALSE(decoupled->planned_touchdowns().empty());
  EXPECT_TRUE(decoupled->stop_reason().empty());

  planners::register_planner("stand_still", "test: stands where it starts",
                             [](const planners::PlannerContext& c) {
                               return std::make_unique<StandStill>(c);
                             });
  const auto names = planners::planner_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "stand_still"), names.end());
  const auto third = planners::make_planner("stand_still", ctx);
  EXPECT_STREQ(third->name(), "stand_still");
  EXPECT_EQ(third->stop_reason(), "stands still");
}

TEST(PlannerRegistry, AnUnknownNameIsAnInputErrorListingTheChoices) {
  const Config cfg = Config::load_default();
  robot::RobotModel model(data_path(cfg.get<std::string>("sim.robot_model")).string());
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  planners::PlannerContext ctx{cfg, model, flat, planners::CrawlStart{}, Vec2(0.5, 0.0), {}};
  try {
    planners::make_planner("astar3000", ctx);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--planner"), std::string::npos) << what;
    EXPECT_NE(what.find("astar3000"), std::string::npos) << what;
    EXPECT_NE(what.find("coupled, decoupled"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace quadstep
