#include "quadstep/planners/registry.h"

#include <algorithm>
#include <mutex>

#include "quadstep/core/error.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/planners/decoupled/decoupled_planner.h"

namespace quadstep::planners {
namespace {

struct Entry {
  std::string name, description;
  PlannerFactory factory;
};

// The coupled planner (Sec. IV-B) on a receding horizon: it replans from the predicted state
// while the committed phase executes; the stall rule of coupled.horizon.
std::unique_ptr<plan::PlannerSource> make_coupled(const PlannerContext& c) {
  const auto params = coupled::CoupledParams::from_config(c.config, c.model);
  const CrawlStart& s = c.start;
  return std::make_unique<coupled::CoupledReferenceSource>(
      params, c.terrain, coupled::preview_start(s.t0, s.com, s.base_rpy, s.feet), c.goal,
      coupled::StallParams::from_config(c.config));
}

// The decoupled planner (Sec. II-A, refs [1, 2]): ARA* body path, footholds, quintic CoM, planned
// at the start; replans on a touch-down off its foothold (the measured feet) and on map changes.
std::unique_ptr<plan::PlannerSource> make_decoupled(const PlannerContext& c) {
  const auto params = decoupled::DecoupledParams::from_config(c.config, c.model);
  const CrawlStart& s = c.start;
  return std::make_unique<decoupled::DecoupledReferenceSource>(
      params, c.terrain,
      decoupled::DecoupledStart::from_preview(
          coupled::preview_start(s.t0, s.com, s.base_rpy, s.feet)),
      c.goal, c.measured_feet);
}

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

std::vector<Entry>& registry() {
  static std::vector<Entry> r = {
      {"coupled", "CMA-ES over durations, CoP and footholds on the cart-table preview (Sec. IV)",
       make_coupled},
      {"decoupled", "ARA* body path, then footholds, then a quintic CoM (Sec. II-A)",
       make_decoupled}};
  return r;
}

}  // namespace

void register_planner(const std::string& name, const std::string& description,
                      PlannerFactory factory) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto& r = registry();
  for (Entry& e : r)
    if (e.name == name) {
      e = {name, description, std::move(factory)};
      return;
    }
  r.push_back({name, description, std::move(factory)});
}

std::vector<std::string> planner_names() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> names;
  for (const Entry& e : registry()) names.push_back(e.name);
  return names;
}

bool has_planner(const std::string& name) {
  const auto names = planner_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::unique_ptr<plan::PlannerSource> make_planner(const std::string& name,
                                                  const PlannerContext& context,
                                                  const std::string& field) {
  PlannerFactory factory;
  std::string known;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (const Entry& e : registry()) {
      if (e.name == name) factory = e.factory;
      known += (known.empty() ? "" : ", ") + e.name;
    }
  }
  if (!factory)
    throw_input_error(field, 0, "", "unknown planner '" + name + "' (choose: " + known + ")");
  return factory(context);
}

}  // namespace quadstep::planners
