#pragma once
// The coupled motion and foothold planner (Sec. IV-B): a PreviewProblem (the 26-variable
// decision vector of the preview schedule → the cost (9) with the velocity (10), MCoT (11) and
// terrain (12) terms and the soft constraints (13), (14) and the terrain boundary) handed to the
// generic optim::CmaEs, on a receding horizon of N = 1 cycle: the next cycle is optimized from
// the predicted state at the end of the phase that executes, warm-started from the previous
// solution and from the covariance its CMA-ES run learned (solver.carry_covariance), and its
// first phase is committed to the MotionPlan.
//
// The paper's solver (λ = 1850, unlimited iterations) took 10–15 min per course; this one uses a
// small λ and a generation cap, warm-started, so one cycle takes milliseconds (bench/).
#include <bit>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/optim/cma_es.h"
#include "quadstep/plan/motion_plan.h"
#include "quadstep/plan/reference_source.h"
#include "quadstep/planners/preview/preview_model.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::planners::coupled {

using preview::PreviewParams;
using preview::PreviewStart;

// The authors' soft constraint (Constraint::computeSoft): weight·‖violation‖₂ + offset, the
// offset added once when any bound is violated.
struct SoftConstraint {
  double weight = 1.0e4;
  double offset = 1.0e3;
  double cost(double violation_norm) const {
    return violation_norm > 0.0 ? weight * violation_norm + offset : 0.0;
  }
};

struct CostParams {
  // Weights of (9): velocity (10), terrain (12), CoM energy / MCoT (11) — Sec. VI-A 300/30/10.
  double velocity = 300.0;
  double terrain = 30.0;
  double cot = 10.0;
  // Soft constraints: CoP in the support polygon shrunk by r (13), preview-model pendulum (14),
  // terrain boundary at `terrain_threshold` of the maximum cost (Sec. VI-A), leg reach (ours).
  SoftConstraint cop;
  SoftConstraint model;
  SoftConstraint terrain_boundary{1.0e3, 5.0e2};
  SoftConstraint reach;
  double terrain_threshold = 0.8;
  // A foothold above the threshold also violates by distance_gain × its distance to the nearest
  // cheap cell (ours, 1/m): the direction out of a forbidden band or gap.
  double distance_gain = 1.0;
  // A foothold's terrain cost is the highest at its centre and ±footprint in x and y, m (ours).
  double footprint = 0.0;
  double max_pendulum_length = 0.65;  // ‖x − p‖ upper bound (14), m
  double max_lean = 0.25;             // atan(|x − p|_xy / h) per axis (14), rad
  Vec2 reach_box{0.30, 0.20};         // stance foot offset from its stance-frame point, m
  // Every foot's HFE, from the knee below, at least this far inside its joint range at every
  // phase end, rad (ours; a reach violation of thigh_length·sin(excess) m).
  double hfe_margin = 0.1;
  // The same for the swing leg along its path (at fractions of the swing), rad (ours).
  double swing_hfe_margin = 0.0;
  // Shin keep-out (ours): HyQ's hind knees point forward and its front knees backward, so a
  // hind foot just before a step up (a front foot just after a step down) puts its shin on the
  // edge. Two checks, both terrain_boundary violations:
  //  - at touch-down: within `shin_length` ahead of a hind foothold (behind a front one) the
  //    terrain rises at most `shin_step` above it (tuned in closed loop on the pallet/stairs);
  //  - at every phase end, for every foot: the shin (foot → knee, PreviewParams::knee with the
  //    hip from the predicted trunk pose) sampled at `shin_samples` points, an edge between two
  //    located by bisection, stays `shin_clearance` above the terrain (vertically over the
  //    foot's own ground, across the shin over a raised edge; a stretched hind leg has its knee
  //    0.3 m ahead).
  double shin_length = 0.15;
  double shin_step = 0.06;
  double shin_clearance = 0.03;
  int shin_samples = 3;
};

// The terms of one evaluation (unweighted where a "violation" is named).
struct CostBreakdown {
  double velocity = 0, cot = 0, terrain = 0;
  double cop_violation = 0, model_violation = 0, terrain_violation = 0, reach_violation = 0;
  double total = 0;
  double max_touchdown_cost = 0;  // highest terrain cost at a new touch-down
  double min_cop_margin = 0;      // smallest CoP distance inside its support polygon, m
  // Feasible: no soft constraint violated (a CoP violation is never reported feasible).
  bool feasible() const {
    return cop_violation == 0 && model_violation == 0 && terrain_violation == 0 &&
           reach_violation == 0;
  }
};

// Decision vector → cost for one start state and velocity command. Constant model, fixed-size
// workspace: evaluate() allocates nothing.
class PreviewProblem final : public optim::Objective {
 public:
  PreviewProblem(const PreviewParams& preview, const CostParams& cost,
                 const terrain::TerrainModel& terrain);

  void set_start(const PreviewStart& start) {
    // (The worker's copy gets the same start every generation: its heading stays. Compared bit
    // for bit, so that −0 and +0 keep their own sines.)
    if (std::bit_cast<std::uint64_t>(start.rpy.z()) != std::bit_cast<std::uint64_t>(start_.rpy.z()))
      heading_ = preview::Heading(start.rpy.z());
    start_ = start;
  }
  // Desired horizontal CoM velocity (world frame).
  void set_command(const Vec2& velocity) { command_ = velocity; }
  const PreviewStart& start() const { return start_; }
  const Vec2& command() const { return command_; }

  ~PreviewProblem() override;
  PreviewProblem(const PreviewProblem&) = delete;
  PreviewProblem& operator=(const PreviewProblem&) = delete;

  double evaluate(const Eigen::Ref<const VecX>& x) override;
  // One generation. With set_threads(2) this thread and a persistent worker thread (its own copy
  // of the problem, same start and command) claim the columns one by one; after a stall (the
  // worker lost its core) a few generations run serially. Every evaluation is a pure function of
  // x, so the costs are the same as serially. No allocation per call.
  void evaluate_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> f) override;
  // Branch and bound over a generation (solver.bound_evaluations, optim::CmaEsOptions::
  // branch_and_bound). bound_batch: every candidate's cost bound, the terms of the rollout alone
  // (the CoP and model constraints, the MCoT, the velocity, the foothold costs and the reach box;
  // about a sixth of an evaluation). complete_batch: in the order of bound + offset, the rest of
  // each evaluation (trunk poses, HFE ranges, shin keep-out, a foothold's distance to a cheap
  // cell) unless the bound already ranks it behind the μ best completed ones and above their best
  // cost: that candidate keeps its bound. The μ best and the best value are exact whatever the
  // order and the thread count. Two threads share both calls as in evaluate_batch.
  bool bound_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> lower) override;
  void complete_batch(const Eigen::Ref<const VecX>& offset, int mu, Eigen::Ref<VecX> f) override;
  // 1 (serial) or 2 threads for evaluate_batch; starts or stops the worker.
  void set_threads(int threads);
  CostBreakdown breakdown(const Eigen::Ref<const VecX>& x);
  // Candidates evaluated (each at least to its bound), and of those evaluated in full.
  long evaluations() const { return evaluations_; }
  long completed_evaluations() const { return completed_; }
  const preview::Rollout& last_rollout() const { return work_; }

 private:
  // One evaluation in two parts: cost_bound (the rollout and the terms that need no trunk pose)
  // fills a PartialCost and returns a lower bound of the cost; cost_rest adds the other
  // violations and returns the cost. A PhaseSummary is what the rest needs of a phase's rollout
  // (compact: the thread of the bound may hand it to the other).
  struct PhaseSummary {
    double duration = 0, foothold_cost = 0;  // foothold_cost: the new foothold's, 0 in stance
    int swing = -1;
    Vec2 com_start = Vec2::Zero(), com_end = Vec2::Zero(), foothold = Vec2::Zero();
  };
  struct PartialCost {
    std::array<PhaseSummary, preview::kNumSlots> phases{};
    double total_time = 0, velocity = 0, cot = 0, terrain = 0, max_td = 0, min_margin = 0;
    double cop_v2 = 0, model_v2 = 0, terrain_v2 = 0, reach_v2 = 0;  // squared violations
  };
  double cost_bound(const Eigen::Ref<const VecX>& x, PartialCost& pc);
  double cost_rest(PartialCost& pc) const;
  double total_cost(const PartialCost& pc) const;
  template <bool kDetail>
  double cost(const Eigen::Ref<const VecX>& x, CostBreakdown* detail);
  struct BranchAndBound;  // branch and bound's shared state
  long run_bnb_job(bool bounds);

  PreviewParams p_;
  CostParams c_;
  const terrain::TerrainModel& terrain_;
  double tan_max_lean_;
  // Per leg, the thigh directions (trunk x, z) at the HFE range's ends moved in by hfe_margin
  // (0, 1: lower, upper) and by swing_hfe_margin (2, 3).
  FootArray<std::array<Vec2, 4>> hfe_limit_dir_{};
  PreviewStart start_;
  preview::Heading heading_;  // the start's yaw (rollouts, the foothold region, the trunk)
  Vec2 command_ = Vec2::Zero();
  preview::Rollout work_{};  // the last candidate's rollout
  PartialCost scratch_;       // evaluate()'s
  long evaluations_ = 0, completed_ = 0;
  std::unique_ptr<BranchAndBound> bnb_;
  struct Worker;
  std::unique_ptr<Worker> worker_;
};

// Covariance carry-over (solver.carry_covariance): the rows and columns of the schedule slots
// from `from` up to, not including, `to` (cyclic) restart from the identity; the slots committed
// since the shape was learned stand for new phases at the horizon's end. No allocation.
void reset_slots(MatX& shape, int from, int to);

// A statically sensible crawl as a CMA-ES start point: durations of `base`, footholds advanced by
// the command, CoP targets in the shared region of consecutive support triangles, the first CoP
// shift corrected for a bounded (DCM-consistent) cart-table motion.
VecX heuristic_seed(const PreviewParams& p, const PreviewStart& start, const Vec2& command,
                    const VecX& base);

struct SolverParams {
  int lambda = 24;
  int lambda_retry = 48;  // λ0 of the cold retries (IPOP doubles it at each restart)
  double parent_fraction = 0.5;  // μ/λ of every run (optim::CmaEsOptions::parent_fraction)
  double sigma_warm = 1.0;  // scaled space [0, 10] per variable (linScalingStrategy)
  double sigma_cold = 3.0;
  long max_generations = 120;
  long max_generations_retry = 400;
  int retry_restarts = 2;     // IPOP restarts of the retry
  long min_eigen_gap = 0;     // generations between eigendecompositions of C (0 = Hansen's rule)
  int threads = 1;            // threads evaluating a generation (1 or 2)
  double f_tolerance = 1e-9;  // TolFun of optim::CmaEsOptions (cost units)
  // Stop a run once feasible (best cost below the smallest soft-constraint offset) and its best
  // improved by at most stagnation_tolerance (relative) over this many generations (0 = off).
  long stagnation_generations = 0;
  long stagnation_generations_retry = 0;
  double stagnation_tolerance = 1e-2;
  // Warm start with the covariance shape the previous cycle's warm run learned (ours; see
  // CoupledPlanner::optimize). Off: every warm run starts from the identity.
  bool carry_covariance = true;
  // The forward run (CoupledPlanner::optimize) replaces the warm solution when its new footholds
  // advance further by forward_margin in total (m); it is skipped when the warm solution is
  // feasible and advances at least forward_skip_lead beyond the forward seed already (ours).
  double forward_margin = 0.05;
  double forward_skip_lead = 0.05;
  // A cold retry stops at its first feasible sample and a warm run polishes from there (ours;
  // CoupledPlanner::retry). Off: the retry runs to its stagnation stop or generation cap.
  bool retry_polish = false;
  // Before a cold retry, every touch-down of the infeasible solution above half the terrain
  // threshold, or failing the touch-down shin check, moves to the nearest cheap cell of its
  // foothold region clear of that check and a warm run starts there; the cold search runs only
  // if that ends infeasible (ours; CoupledPlanner::retry).
  bool retry_repair = true;
  double repair_extent = 1.0;  // the repair's search box around the region's centre, in regions
  // Branch and bound over each generation (ours; PreviewProblem::bound_batch/complete_batch): the
  // candidates outside the μ best end at their cost bounds; CMA-ES reads only those μ.
  bool bound_evaluations = true;
  std::uint64_t seed = 1;
};

struct CoupledParams {
  PreviewParams preview;
  CostParams cost;
  SolverParams solver;
  double speed = 0.1;          // commanded speed towards the goal, m/s
  double approach_time = 2.0;  // command = (goal − CoM)/approach_time, capped at speed, s
  // Stop when the predicted CoM is this close to the goal, or this close to the goal's line
  // across the course (the start → goal direction): the crawl sways the CoM sideways, m.
  double goal_tolerance = 0.05;
  double stop_duration = 1.5;    // final four-foot phase to rest at the goal, s
  double hold_duration = 0.8;    // four-foot rest phase after an infeasible cycle, s
  int max_holds = 3;             // consecutive holds before giving up
  double max_course_time = 120;  // s of planned time before giving up
  int commit_phases = 1;         // phases committed per optimization (receding horizon)
  double launch_duration = 1.0;  // four-foot launch phase from rest, s
  // Command feedback (ours): at cruise, the speed handed to (10) is the commanded speed times the
  // ratio of the planner's command to the committed CoM speed over the last committed cycle,
  // within [1 − max_speed_correction, 1 + max_speed_correction] of it (0 = off).
  double max_speed_correction = 0.0;
  // config/coupled.yaml and the robot's kinematic data (updates `model` at its default posture).
  static CoupledParams from_config(const Config& cfg, robot::RobotModel& model);
};

// Where a cycle's CMA-ES work went (reports, bench/): evaluations and runs of each kind.
struct CycleWork {
  long warm = 0, cold = 0, forward = 0, forward_cold = 0;  // evaluations
  int cold_runs = 0, forward_runs = 0, forward_cold_runs = 0;
  int slow_cycles = 0;  // half- and zero-speed cycles after an infeasible one
  // Cycles with an obstacle ahead whose forward run was skipped (SolverParams::forward_skip_lead).
  int forward_skipped = 0;
  // Cycles whose solution is the forward run's (after its retry), and whose warm run ended
  // infeasible.
  int forward_taken = 0, forward_retry_taken = 0, warm_infeasible = 0;
  // Retries (warm and forward) that began with a repair (SolverParams::retry_repair), and those
  // the repair ended feasible, without the cold search. Their evaluations count as the retry's.
  int repair_runs = 0, repair_feasible = 0;
  long completed = 0;  // of all the cycle's evaluations, those past their bound (in full)
  void add(const CycleWork& o) {
    completed += o.completed;
    forward_taken += o.forward_taken;
    forward_retry_taken += o.forward_retry_taken;
    warm_infeasible += o.warm_infeasible;
    repair_runs += o.repair_runs;
    repair_feasible += o.repair_feasible;
    warm += o.warm;
    cold += o.cold;
    forward += o.forward;
    forward_cold += o.forward_cold;
    cold_runs += o.cold_runs;
    forward_runs += o.forward_runs;
    forward_cold_runs += o.forward_cold_runs;
    slow_cycles += o.slow_cycles;
    forward_skipped += o.forward_skipped;
  }
};

struct CycleResult {
  VecX x;
  CostBreakdown cost;
  bool feasible = false;
  bool retried = false;
  long evaluations = 0;
  double seconds = 0.0;
  CycleWork work;
};

// One cycle: CMA-ES on the PreviewProblem, warm (small σ from the previous solution) and, if the
// best is infeasible, a cold retry (large σ, IPOP restarts).
class CoupledPlanner {
 public:
  CoupledPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain);
  CycleResult optimize(const PreviewStart& start, const Vec2& command, const VecX& x0);
  // New random streams (solver seed + k) for both CMA-ES runs: a hold replans from nearly the
  // same state, and the same stream would find the same infeasible cycle again (ours).
  void reseed(std::uint64_t k);
  PreviewProblem& problem() { return problem_; }
  const CoupledParams& params() const { return params_; }
  // The covariance shape the next warm run starts from (carry_covariance), scaled space.
  const MatX& warm_shape() const { return shape_; }

 private:
  // The retry of an infeasible solution `from` of the cycle from `start` (`dir`: along the
  // course): with retry_repair, first a warm run from `from` with its costly footholds moved onto
  // cheap cells; if that ends infeasible, the cold search: its best point, or with retry_polish
  // the warm run's polish of its first feasible sample. Adds its evaluations to `evaluations`.
  VecX retry(const VecX& from, const PreviewStart& start, const Vec2& dir, long& evaluations,
             CycleWork& work);
  // A warm run (small σ) from x0 after this cycle's warm run: the forward run and the polish.
  const optim::CmaEsResult& warm_run_from(const VecX& x0);

  CoupledParams params_;
  const terrain::TerrainModel& terrain_;
  PreviewProblem problem_;
  optim::CmaEs warm_, cold_;
  optim::CmaEs repair_;  // the repair's warm run (retry_repair), on a stream of its own
  // The last warm run's covariance, normalized to trace n, and the slot its horizon began at
  // (carry_covariance). Preallocated.
  MatX shape_;
  int shape_slot_ = -1;
};

// A committed touch-down (for reports and tests).
struct Touchdown {
  double t = 0;
  Foot foot = Foot::LF;
  Vec3 pos = Vec3::Zero();
  double cost = 0;
};

// The receding horizon: optimize a cycle from the predicted state, commit its first phase(s),
// repeat; stop at the goal with four feet down.
class RecedingPlanner {
 public:
  RecedingPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain,
                  const PreviewStart& start, const Vec2& goal);

  // Plans and commits the next phase(s). Returns false once done.
  bool step();
  // Steps until done (plan-only mode).
  void plan_all();

  const plan::MotionPlan& plan() const { return plan_; }
  plan::MotionPlan& mutable_plan() { return plan_; }
  bool done() const { return done_; }
  bool failed() const { return failed_; }
  bool reached_goal() const { return done_ && !failed_; }
  // Start time of the last committed preview phase (the one executing while the next is planned).
  double last_commit_start() const { return last_commit_start_; }
  const PreviewStart& predicted() const { return state_; }
  const CoupledParams& params() const { return planner_.params(); }

  // Reports.
  const std::vector<double>& cycle_seconds() const { return cycle_seconds_; }
  const std::vector<long>& cycle_evaluations() const { return cycle_evals_; }
  const std::vector<Touchdown>& touchdowns() const { return touchdowns_; }
  // CoP at every committed phase boundary (linear in between), with its time.
  const std::vector<std::pair<double, Vec2>>& cop_path() const { return cop_path_; }
  // Support polygon (stance feet, xy) of every committed preview phase.
  const std::vector<std::vector<Vec2>>& support_polygons() const { return polygons_; }
  // The last optimized cycle (its cost terms say why a cycle was infeasible).
  const CycleResult& last_cycle() const { return last_cycle_; }
  int holds() const { return holds_total_; }
  int infeasible_cycles() const { return infeasible_; }
  int retries() const { return retries_; }
  // The CMA-ES work of all cycles so far.
  const CycleWork& work() const { return work_; }
  // Planned CoM speed along the course over the walking part, from the 4th touch-down to the
  // 4th last (no launch, no stop), m/s; 0 with 8 or fewer touch-downs.
  double steady_speed() const;

 private:
  void commit(const preview::PhaseRollout& ph);
  void rest(const Vec2& target, double duration);

  const terrain::TerrainModel& terrain_;
  CoupledPlanner planner_;
  PreviewStart state_;
  Vec2 goal_;
  Vec2 course_dir_ = Vec2::UnitX();  // start → goal, unit
  VecX x_;
  plan::MotionPlan plan_;
  double t0_ = 0.0;
  double last_commit_start_ = 0.0;
  bool done_ = false, failed_ = false;
  int holds_ = 0, holds_total_ = 0, infeasible_ = 0, retries_ = 0;
  CycleResult last_cycle_;
  CycleWork work_;
  // The last committed cycle's phases (command feedback): CoM travel along the course and the
  // planner's command along it times the phase duration; a rest empties it.
  struct Committed {
    double travel = 0.0, commanded = 0.0;
  };
  std::array<Committed, preview::kNumSlots> committed_{};
  int committed_count_ = 0;
  double command_along_ = 0.0;  // of the cycle being committed
  std::vector<double> cycle_seconds_;
  std::vector<long> cycle_evals_;
  std::vector<Touchdown> touchdowns_;
  std::vector<std::pair<double, Vec2>> cop_path_;
  std::vector<std::vector<Vec2>> polygons_;
};

// The closed loop's reference source: samples the committed plan every control tick and plans
// the next phase as soon as the last committed one starts executing.
class CoupledReferenceSource final : public plan::ReferenceSource {
 public:
  CoupledReferenceSource(const CoupledParams& params, const terrain::TerrainModel& terrain,
                         const PreviewStart& start, const Vec2& goal);
  void reference(const RobotState& state, plan::Reference& ref) override;
  bool finished(double t) const override;
  const RecedingPlanner& planner() const { return planner_; }

 private:
  RecedingPlanner planner_;
};

// The standing start of a plan: CoM, attitude and feet (world), at rest, CoP under the CoM.
PreviewStart preview_start(double t, const Vec3& com, const Vec3& rpy, const FootArray<Vec3>& feet);

}  // namespace quadstep::planners::coupled
