#include "quadstep/planners/coupled/coupled_planner.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>
#include <vector>

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "quadstep/core/math.h"
#include "quadstep/robot/robot_model.h"

namespace quadstep::planners::coupled {
namespace {

using preview::kNumSlots;
using preview::Layout;
using preview::shift_to_world;

optim::CmaEsOptions solver_options(const CoupledParams& p, bool cold, std::uint64_t k = 0) {
  optim::CmaEsOptions o;
  o.lambda = cold ? p.solver.lambda_retry : p.solver.lambda;
  o.parent_fraction = p.solver.parent_fraction;
  o.sigma0 = cold ? p.solver.sigma_cold : p.solver.sigma_warm;
  o.seed = p.solver.seed + (cold ? 7919 : 0) + 104729 * k;
  p.preview.bounds(o.lower, o.upper);
  o.scale_to_bounds = true;
  o.max_generations = cold ? p.solver.max_generations_retry : p.solver.max_generations;
  o.f_tolerance = p.solver.f_tolerance;
  o.max_restarts = cold ? p.solver.retry_restarts : 0;
  o.preallocate_restarts = true;
  o.min_eigen_gap = p.solver.min_eigen_gap;
  o.branch_and_bound = p.solver.bound_evaluations;
  // Feasible below the smallest offset: any violated soft constraint adds more than its offset.
  const CostParams& c = p.cost;
  o.stagnation_level =
      std::min({c.cop.offset, c.model.offset, c.terrain_boundary.offset, c.reach.offset});
  o.stagnation_generations =
      cold ? p.solver.stagnation_generations_retry : p.solver.stagnation_generations;
  o.stagnation_tolerance = p.solver.stagnation_tolerance;
  // The polished retry ends at its first feasible sample (CoupledPlanner::retry).
  if (cold && p.solver.retry_polish) o.f_target = o.stagnation_level;
  return o;
}

// The repair's warm run (CoupledPlanner::retry): the warm run's options on a stream of its own,
// so that a repair that ends infeasible leaves the warm and cold runs' streams as they were.
optim::CmaEsOptions repair_options(const CoupledParams& p, std::uint64_t k = 0) {
  optim::CmaEsOptions o = solver_options(p, false, k);
  o.seed += 3571;
  return o;
}

SoftConstraint soft(const Config& cfg, const std::string& key) {
  return {cfg.get_positive(key + ".weight"), cfg.get<double>(key + ".offset")};
}

Vec2 line_intersection(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Vec2 r = b - a, q = d - c;
  const double den = r.x() * q.y() - r.y() * q.x();
  if (std::abs(den) < 1e-12) return 0.5 * (a + c);
  const Vec2 w = c - a;
  return a + r * ((w.x() * q.y() - w.y() * q.x()) / den);
}

Vec2 incenter(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double la = (b - c).norm(), lb = (c - a).norm(), lc = (a - b).norm();
  const double s = la + lb + lc;
  return s > 1e-12 ? Vec2((la * a + lb * b + lc * c) / s) : Vec2((a + b + c) / 3.0);
}

// CoP target for the end of a phase of `slot`: the incentre of the region shared by the two
// support triangles of the side that swings next (the opposite side's feet and the crossing of
// the quad's diagonals).
Vec2 cop_target(int slot, const FootArray<Vec2>& f) {
  const Vec2 x =
      line_intersection(f[idx(Foot::LF)], f[idx(Foot::RH)], f[idx(Foot::RF)], f[idx(Foot::LH)]);
  // Slots 0-2 end inside the LH/LF swing triangles (the right side carries), 3-5 the RH/RF ones.
  if (slot <= 2) return incenter(f[idx(Foot::RF)], f[idx(Foot::RH)], x);
  return incenter(f[idx(Foot::LF)], f[idx(Foot::LH)], x);
}

// Fractions of a swing at which the swing leg's HFE range is checked (ours: mid-swing, where the
// foot is highest, and 0.7, where a hind foot swinging down a step is ahead and still high).
constexpr std::array<double, 2> kSwingChecks = {0.5, 0.7};

// A foothold's distance to the nearest point whose terrain cost is at most the threshold
// (TerrainModel::distance_to_cheap, searched every kCheapStep up to kCheapRange, m): the gradient
// of the terrain boundary (ours). Without it every foothold inside a forbidden band or gap costs
// exactly the maximum, and CMA-ES sees a plateau with no direction back to the cheap cells (its
// weight: CostParams::distance_gain).
constexpr double kCheapStep = 0.01, kCheapRange = 0.3;

// The touch-down shin check (ours, CostParams::shin_step): of the three points at k/3 of
// shin_length on the shin's side of foothold f (ahead of a hind foot, behind a front one, along
// the heading (cy, sy)), the k-th one's rise above the foothold's ground z0 beyond shin_step
// (> 0: the shin would touch it). Used by the cost (cost_rest) and the retry's repair.
double touchdown_shin_rise(const terrain::TerrainModel& terrain, const CostParams& c, int swing,
                           const Vec2& f, double z0, double cy, double sy, int k) {
  const double side = swing >= idx(Foot::LH) ? 1.0 : -1.0;
  const double s = side * c.shin_length * k / 3.0;
  return terrain.height(f.x() + s * cy, f.y() + s * sy) - z0 - c.shin_step;
}

// Terrain-aware start points (ours): the heuristic crawl with each swing foothold moved to a
// cheap cell (cost ≤ `limit`) of its foothold region: the one nearest the nominal foothold
// (`forward` = false), or the nearest at or ahead of it along `dir` (`forward` = true, to step
// across a gap rather than stop before it). The footshift does not change the CoM rollout, so
// one rollout gives every phase's CoM. The near seed keeps a cheap nominal foothold; the forward
// one snaps every foothold to the region's 2 cm grid. `obstacle`: a foothold region (of the
// forward seed) holds an expensive cell. `extent` scales the searched box around the region's
// centre (SolverParams::repair_extent). With `shin` (the retry's repair) a foothold must also pass
// the touch-down shin check (CostParams::shin_step), and one that fails it moves too.
VecX terrain_seed(const PreviewParams& p, const terrain::TerrainModel& terrain,
                  const PreviewStart& start, const VecX& x_in, const Vec2& dir, double limit,
                  bool forward, bool* obstacle = nullptr, double extent = 1.0,
                  const CostParams* shin = nullptr) {
  if (obstacle) *obstacle = false;
  VecX x = x_in;
  preview::Rollout ro;
  preview::rollout(p, start, x, ro);
  const double yaw = start.rpy.z();
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  constexpr double kStep = 0.02;
  for (int i = 0; i < kNumSlots; ++i) {
    const preview::PhaseRollout& ph = ro[i];
    if (ph.swing < 0 || ph.duration <= 1e-9) continue;
    const Vec2 nominal = ph.feet_end[ph.swing];
    // The cost's touch-down shin check (touchdown_shin_rise) at w.
    auto shin_clear = [&](const Vec2& w) {
      if (!shin) return true;
      const double z0 = terrain.height(w.x(), w.y());
      for (int k = 1; k <= 3; ++k)
        if (touchdown_shin_rise(terrain, *shin, ph.swing, w, z0, cy, sy, k) > 0.0) return false;
      return true;
    };
    if (!forward && terrain.cost(nominal.x(), nominal.y()) <= limit && shin_clear(nominal))
      continue;
    const Vec2 com = ph.end.com_pos.head<2>();
    const Vec2 base = com + shift_to_world(p.stance[ph.swing], yaw);
    const int k = Layout::footshift(ph.slot);
    // The grid is the foothold region (CoM-relative shifts), whatever the variables are.
    const Vec2 cur = shift_to_world(nominal - base, -yaw);
    double best = std::numeric_limits<double>::infinity();
    Vec2 best_shift = cur;
    const int nx = static_cast<int>(extent * p.footshift.x() / kStep),
              ny = static_cast<int>(extent * p.footshift.y() / kStep);
    for (int a = -nx; a <= nx; ++a)
      for (int b = -ny; b <= ny; ++b) {
        const Vec2 sh(a * kStep, b * kStep);
        const Vec2 w = base + Vec2(cy * sh.x() - sy * sh.y(), sy * sh.x() + cy * sh.y());
        const double along = (w - nominal).dot(dir);
        if (forward && along < -1e-9) continue;
        // Cheap with its neighbours (a margin for the tracking error), nearest the nominal.
        bool ok = terrain.cost(w.x(), w.y()) <= limit;
        if (!ok && obstacle) *obstacle = true;
        for (const Vec2& o : {Vec2(kStep, 0), Vec2(-kStep, 0), Vec2(0, kStep), Vec2(0, -kStep)})
          ok = ok && terrain.cost(w.x() + o.x(), w.y() + o.y()) <= limit;
        if (!ok || !shin_clear(w)) continue;
        const double d = (sh - cur).squaredNorm();
        if (d < best) {
          best = d;
          best_shift = sh;
        }
      }
    const Vec2 target = base + shift_to_world(best_shift, yaw);
    x.segment<2>(k) = preview::foothold_variables(p, static_cast<Foot>(ph.swing), com,
                                                  ph.feet_start[ph.swing], target, yaw);
  }
  VecX lo, hi;
  p.bounds(lo, hi);
  return x.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace

void reset_slots(MatX& shape, int from, int to) {
  for (int k = from; k != to; k = (k + 1) % kNumSlots) {
    const int o = Layout::duration(k);
    const int w = Layout::is_swing(k) ? 5 : 3;  // T, δp (and δf)
    shape.middleRows(o, w).setZero();
    shape.middleCols(o, w).setZero();
    shape.block(o, o, w, w).setIdentity();
  }
}

VecX heuristic_seed(const PreviewParams& p, const PreviewStart& start, const Vec2& command,
                    const VecX& base) {
  // A statically sensible crawl for CMA-ES to refine: footholds advanced by the command over
  // half a cycle, the CoP at the shared region of consecutive support triangles, and the first
  // CoP shift corrected so that the divergent component of motion ends at the last CoP target
  // (a bounded cart-table motion, as the scripted crawl's DCM pass).
  VecX x = base;
  const double yaw = start.rpy.z();
  const Vec2 cmd_h = shift_to_world(command, -yaw);
  double cycle = 0.0;
  for (int k = 0; k < kNumSlots; ++k) cycle += x[Layout::duration(k)];
  VecX lo, hi;
  p.bounds(lo, hi);
  // CoP shifts: zero relative to the stabilizing shift (the divergent component ends on the
  // CoP every phase); CMA-ES moves the CoP into the support regions. The CoM rollout does not
  // depend on the footholds, so one rollout gives every phase's CoM.
  for (int k = 0; k < kNumSlots; ++k) x.segment<2>(Layout::cop_shift(k)).setZero();
  preview::Rollout ro;
  preview::rollout(p, start, x, ro);
  // The body's centre line (horizontal frame): the footholds stay on it while the CoM sways.
  Vec2 centre = Vec2::Zero();
  for (const Vec3& f : start.feet) centre += 0.25 * f.head<2>();
  const double line_y = shift_to_world(centre, -yaw).y();
  for (int i = 0; i < kNumSlots; ++i) {
    const preview::PhaseRollout& ph = ro[i];
    if (ph.swing < 0) continue;
    // Stance frame of the touch-down CoM, advanced by half a cycle of the command, on the line.
    const Vec2 com = ph.end.com_pos.head<2>();
    const Vec2 c_h = shift_to_world(com, -yaw);
    const Vec2 shift = Vec2(0.5 * cycle * cmd_h.x(), line_y - c_h.y())
                           .cwiseMax(-p.footshift)
                           .cwiseMin(p.footshift);
    const Vec2 target = com + shift_to_world(p.stance[ph.swing] + shift, yaw);
    x.segment<2>(Layout::footshift(ph.slot)) = preview::foothold_variables(
        p, static_cast<Foot>(ph.swing), com, ph.feet_start[ph.swing], target, yaw);
  }
  return x.cwiseMax(lo).cwiseMin(hi);
}

// ---------------------------------------------------------------- parameters

CoupledParams CoupledParams::from_config(const Config& cfg, robot::RobotModel& model) {
  CoupledParams p;
  p.preview = PreviewParams::from_config(cfg, model);
  const std::string c = "coupled.cost.";
  p.cost.velocity = cfg.get<double>(c + "velocity_weight");
  p.cost.terrain = cfg.get<double>(c + "terrain_weight");
  p.cost.cot = cfg.get<double>(c + "cot_weight");
  p.cost.cop = soft(cfg, c + "cop_constraint");
  p.cost.model = soft(cfg, c + "model_constraint");
  p.cost.terrain_boundary = soft(cfg, c + "terrain_constraint");
  p.cost.reach = soft(cfg, c + "reach_constraint");
  p.cost.terrain_threshold = cfg.get_positive(c + "terrain_constraint.threshold");
  p.cost.max_pendulum_length = cfg.get_positive(c + "model_constraint.max_length");
  p.cost.max_lean = cfg.get_positive(c + "model_constraint.max_lean");
  const auto reach = cfg.get_list(c + "reach_constraint.box", 2);
  p.cost.reach_box = Vec2(reach[0], reach[1]);
  p.cost.hfe_margin = cfg.get<double>(c + "reach_constraint.hfe_margin");
  p.cost.swing_hfe_margin = cfg.get<double>(c + "reach_constraint.swing_hfe_margin");
  p.cost.shin_length = cfg.get_positive(c + "shin_constraint.length");
  p.cost.shin_step = cfg.get_positive(c + "shin_constraint.step");
  p.cost.shin_clearance = cfg.get_positive(c + "shin_constraint.clearance");
  p.cost.shin_samples = std::max(1, cfg.get<int>(c + "shin_constraint.samples"));
  p.cost.footprint = cfg.get<double>(c + "terrain_constraint.footprint");
  p.cost.distance_gain = cfg.get<double>(c + "terrain_constraint.distance_gain");
  if (p.cost.distance_gain < 0.0)
    throw_input_error(cfg.file_of(c + "terrain_constraint.distance_gain"), 0,
                      c + "terrain_constraint.distance_gain", "must be >= 0");
  const std::string s = "coupled.solver.";
  p.solver.lambda = cfg.get<int>(s + "lambda");
  p.solver.lambda_retry = cfg.get<int>(s + "lambda_retry");
  p.solver.parent_fraction = cfg.get_positive(s + "parent_fraction");
  if (p.solver.parent_fraction > 1.0)
    throw_input_error(cfg.file_of(s + "parent_fraction"), 0, s + "parent_fraction",
                      "must be in (0, 1]");
  p.solver.sigma_warm = cfg.get_positive(s + "sigma_warm");
  p.solver.sigma_cold = cfg.get_positive(s + "sigma_cold");
  p.solver.max_generations = cfg.get<long>(s + "max_generations");
  p.solver.max_generations_retry = cfg.get<long>(s + "max_generations_retry");
  p.solver.retry_restarts = cfg.get<int>(s + "retry_restarts");
  p.solver.seed = cfg.get<std::uint64_t>(s + "seed");
  p.solver.min_eigen_gap = cfg.get<long>(s + "min_eigen_gap");
  p.solver.threads = cfg.get<int>(s + "threads");
  if (p.solver.threads < 1 || p.solver.threads > 2)
    throw_input_error(cfg.file_of(s + "threads"), 0, s + "threads", "must be 1 or 2");
  p.solver.f_tolerance = cfg.get_positive(s + "f_tolerance");
  p.solver.stagnation_generations = cfg.get<long>(s + "stagnation_generations");
  p.solver.stagnation_generations_retry = cfg.get<long>(s + "stagnation_generations_retry");
  p.solver.stagnation_tolerance = cfg.get_positive(s + "stagnation_tolerance");
  p.solver.carry_covariance = cfg.get<bool>(s + "carry_covariance");
  p.solver.bound_evaluations = cfg.get<bool>(s + "bound_evaluations");
  p.solver.forward_margin = cfg.get<double>(s + "forward_margin");
  p.solver.forward_skip_lead = cfg.get<double>(s + "forward_skip_lead");
  p.solver.retry_polish = cfg.get<bool>(s + "retry_polish");
  p.solver.retry_repair = cfg.get<bool>(s + "retry_repair");
  p.solver.repair_extent = cfg.get_positive(s + "repair_extent");
  const std::string h = "coupled.horizon.";
  p.speed = cfg.get_positive(h + "speed");
  p.approach_time = cfg.get_positive(h + "approach_time");
  p.goal_tolerance = cfg.get_positive(h + "goal_tolerance");
  p.stop_duration = cfg.get_positive(h + "stop_duration");
  p.hold_duration = cfg.get_positive(h + "hold_duration");
  p.max_holds = cfg.get<int>(h + "max_holds");
  p.max_course_time = cfg.get_positive(h + "max_course_time");
  p.commit_phases = std::max(1, cfg.get<int>(h + "commit_phases"));
  p.launch_duration = cfg.get_positive(h + "launch_duration");
  p.max_speed_correction = cfg.get<double>(h + "max_speed_correction");
  if (p.max_speed_correction < 0.0 || p.max_speed_correction >= 1.0)
    throw_input_error(cfg.file_of(h + "max_speed_correction"), 0, h + "max_speed_correction",
                      "must be in [0, 1)");
  return p;
}

PreviewStart preview_start(double t, const Vec3& com, const Vec3& rpy,
                           const FootArray<Vec3>& feet) {
  PreviewStart s;
  s.t = t;
  s.slot = 0;
  s.com_pos = com;
  s.cop = com.head<2>();
  s.rpy = rpy;
  s.feet = feet;
  return s;
}

// ---------------------------------------------------------------- the problem

PreviewProblem::PreviewProblem(const PreviewParams& preview, const CostParams& cost,
                               const terrain::TerrainModel& terrain)
    : p_(preview), c_(cost), terrain_(terrain), tan_max_lean_(std::tan(cost.max_lean)) {
  for (int l = 0; l < kNumLegs; ++l)
    for (int e = 0; e < 4; ++e) {
      const double margin = e < 2 ? c_.hfe_margin : c_.swing_hfe_margin;
      const double q = p_.hfe_range[l][e % 2] + (e % 2 == 0 ? margin : -margin);
      hfe_limit_dir_[l][e] = Vec2(-std::sin(q), -std::cos(q));
    }
}

double PreviewProblem::evaluate(const Eigen::Ref<const VecX>& x) { return cost<false>(x, nullptr); }

// Linux futex on a 32-bit atomic (ours, instead of std::atomic::wait/notify_one: with GCC 12's
// libstdc++ a two-thread handoff through them hung, both threads asleep, within ~10^5-10^6
// generations; measured with a stress loop of evaluate_batch). futex_wait sleeps while the word
// equals `expected`, at most `timeout` (a safety net: a lost wake-up then costs a timeout, not a
// hang); futex_wake enters the kernel. Each thread calls futex_wake only for a peer that announced
// its sleep (Worker::sleep_until_changed): both sides store, then load, with seq_cst, so either
// the waker sees the announcement or the sleeper sees the new word (and futex_wait, which compares
// the word in the kernel, returns at once).
void futex_wait(const std::atomic<std::uint32_t>& word, std::uint32_t expected,
                std::chrono::microseconds timeout) {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  const timespec ts{static_cast<time_t>(timeout.count() / 1000000),
                    static_cast<long>(timeout.count() % 1000000) * 1000};
  syscall(SYS_futex, reinterpret_cast<const std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected,
          &ts, nullptr, 0);
}
void futex_wake(std::atomic<std::uint32_t>& word) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, 1, nullptr,
          nullptr, 0);
}

// Yields the core while `word` equals `value`, at most `spins` times; true if it changed. A
// yield, not a busy-wait: with another busy process on the machine a busy-waiting thread keeps
// its peer off the core (measured: one flat cycle beside a busy thread took 45-47 ms with a
// 100 µs busy-wait on both sides, 29-30 ms with yields).
bool yield_while_equal(const std::atomic<std::uint32_t>& word, std::uint32_t value, int spins) {
  for (int i = 0; i < spins; ++i) {
    if (word.load(std::memory_order_acquire) != value) return true;
    std::this_thread::yield();
  }
  return word.load(std::memory_order_acquire) != value;
}

// Branch and bound's state for one generation (bound_batch, then complete_batch), shared by the
// two threads: each candidate's partial cost, bound and key (bound + offset), the order of the
// keys (each thread sorts them itself, the same way), and the μ smallest keys of the completed
// candidates with their smallest cost. A candidate whose key is above the μ-th of those (and
// whose bound is above their best cost) cannot be among the μ best or be the best: the μ-th
// smallest key of a subset of the completed ones is at least that of all of them, so the test is
// safe with any value published so far, and the μ best are the same whatever the order and the
// threads. The shared counters each have their own cache line, and what a candidate hands over
// to the thread that completes it is its compact PartialCost (0.5 kB; handing over the 2.1 kB
// rollout made BM_Generation 10 % slower on two threads).
struct PreviewProblem::BranchAndBound {
  std::vector<PartialCost> partial;
  std::vector<double> key, best_keys;
  std::array<std::vector<int>, 2> order;  // per thread
  int mu = 0;                             // μ
  const double* data = nullptr;
  Eigen::Index rows = 0, stride = 0, cols = 0;
  const double* offset = nullptr;
  double* out = nullptr;
  std::vector<double> bound;  // each candidate's cost bound
  alignas(64) std::atomic<Eigen::Index> next_rest{0};  // the next position to claim
  // The μ-th smallest completed key (+inf until μ are completed) and the smallest completed cost,
  // published under `lock` by completed(), read without it by behind().
  alignas(64) std::atomic<double> threshold{0}, best_cost{0};
  std::atomic_flag lock = ATOMIC_FLAG_INIT;
  // Keys in best_keys (at most μ), written under `lock`: on the lock's line, not on the line of
  // the vectors both threads read (each write there cost the other thread a miss).
  int kept = 0;

  // Sizes the buffers for `n` candidates (allocates only when n exceeds every earlier batch).
  void prepare_bounds(Eigen::Index n) {
    if (static_cast<Eigen::Index>(key.size()) < n) {
      partial.resize(n);
      bound.resize(n);
      key.resize(n);
      best_keys.resize(n);
      for (auto& o : order) o.resize(n);
    }
    cols = n;
  }
  void prepare_rest(int mu_) {
    mu = std::clamp(mu_, 1, static_cast<int>(cols));
    kept = 0;
    threshold.store(std::numeric_limits<double>::infinity(), std::memory_order_relaxed);
    best_cost.store(std::numeric_limits<double>::infinity(), std::memory_order_relaxed);
    next_rest.store(0, std::memory_order_relaxed);
  }
  bool behind(Eigen::Index k) const {
    return key[k] > threshold.load(std::memory_order_relaxed) &&
           bound[k] > best_cost.load(std::memory_order_relaxed);
  }
  // A completed candidate: its cost, and its key into the sorted μ smallest.
  void completed(double cost, double k) {
    if (std::isnan(k)) k = std::numeric_limits<double>::infinity();  // NaN ranks worst
    // Neither among the μ smallest keys nor below the best cost: nothing to record, and no lock
    // (the published values only fall, so a stale one still says so).
    if (k >= threshold.load(std::memory_order_relaxed) &&
        !(cost < best_cost.load(std::memory_order_relaxed)))
      return;
    while (lock.test_and_set(std::memory_order_acquire)) std::this_thread::yield();
    if (cost < best_cost.load(std::memory_order_relaxed))
      best_cost.store(cost, std::memory_order_relaxed);
    if (kept < mu || k < best_keys[mu - 1]) {
      int i = kept < mu ? kept++ : mu - 1;  // when full, the largest key drops out
      for (; i > 0 && best_keys[i - 1] > k; --i) best_keys[i] = best_keys[i - 1];
      best_keys[i] = k;
      if (kept == mu) threshold.store(best_keys[mu - 1], std::memory_order_relaxed);
    }
    lock.clear(std::memory_order_release);
  }
};

// The worker of evaluate_batch: its own problem and one job at a time (a generation's columns).
// Both threads claim the columns one by one from a shared counter, so neither waits for the
// other's share: a thread that drew cheap candidates takes more of them (on the obstacle courses
// a candidate's cost varies: a foothold in a gap searches for the nearest cheap cell), and a
// thread the OS preempts (another process on the core) holds back one evaluation, not half a
// generation. A generation takes ~0.1–0.5 ms, not much longer than waking a sleeping thread, so
// both threads spin (yielding) before they sleep on a job counter (a futex): the worker between
// generations (the caller's ask and tell), the caller for the worker's last column (one
// evaluation). A wake system call is made only for a thread that announced its sleep.
struct PreviewProblem::Worker {
  // The job: every column (evaluate_batch), or branch and bound's bounds or completions.
  enum class Mode { kEvaluate, kBound, kComplete };
  explicit Worker(const PreviewProblem& parent)
      : problem(parent.p_, parent.c_, parent.terrain_), thread([this] { run(); }) {}
  ~Worker() {
    quit.store(true);
    posted.fetch_add(1);
    futex_wake(posted);
    thread.join();
  }
  // Yields before a sleep: the worker's, waiting for the next generation, and the caller's,
  // waiting for the worker's last column (one evaluation).
  static constexpr int kIdleSpins = 2000, kJobSpins = 200;
  // A wait for the worker's last evaluation longer than kStall (a generation takes 0.1–0.5 ms,
  // an evaluation a few µs) means the OS took its core away (another busy process); the next
  // kSerialGenerations generations then run on the calling thread alone, as threads: 1 (ours:
  // with a CPU hog beside it, plan-only gap25 took 12.7–13.5 s with fixed halves, 5.8–7.6 s on
  // one thread, 5.8–6.9 s with this fallback; config/coupled.yaml solver.threads).
  static constexpr std::chrono::microseconds kStall{500};
  static constexpr int kSerialGenerations = 50;
  // Longest futex sleeps: the idle worker's and the caller's wait for the worker's last column.
  static constexpr std::chrono::microseconds kIdleTimeout{5000}, kJobTimeout{1000};
  // Evaluates claimed columns of the posted job with `pb` until none is left; returns how many.
  long drain(PreviewProblem& pb) {
    const Eigen::Map<const MatX, 0, Eigen::OuterStride<>> X(data, rows, cols,
                                                            Eigen::OuterStride<>(stride));
    long count = 0;
    for (Eigen::Index k; (k = next.fetch_add(1, std::memory_order_relaxed)) < cols; ++count)
      out[k] = pb.evaluate(X.col(k));
    return count;
  }
  // A bound job on thread `t` (0 the caller, 1 the worker) of `threads`: the bounds of a fixed
  // share of the candidates (a bound is short; claiming them one by one cost more), the caller's
  // the first kCallerBoundShare of them. Returns how many.
  // The caller's share is the larger one: the worker starts its share later (0.7 µs after the
  // post) and takes longer per bound (0.87 against 0.76 µs: the samples come from the caller's
  // cache); with halves the caller waited 3.2 µs a generation for it (stepping stones, seed 1).
  static constexpr double kCallerBoundShare = 0.54;
  static long drain_bounds(BranchAndBound& R, PreviewProblem& pb, int t, int threads) {
    const Eigen::Map<const MatX, 0, Eigen::OuterStride<>> X(R.data, R.rows, R.cols,
                                                            Eigen::OuterStride<>(R.stride));
    const Eigen::Index mine = std::clamp<Eigen::Index>(
        std::lround(kCallerBoundShare * static_cast<double>(R.cols)), 1, R.cols - 1);
    const Eigen::Index b0 = threads == 1 ? 0 : t * mine, b1 = threads == 1 || t == 1 ? R.cols : mine;
    for (Eigen::Index k = b0; k < b1; ++k) R.out[k] = R.bound[k] = pb.cost_bound(X.col(k), R.partial[k]);
    return b1 - b0;
  }
  // A completion job on thread `t`: its own order of the keys, then the rests of the candidates
  // it claims in that order, unless the bounds show one behind the head. Returns how many it
  // completed.
  static long drain_rest(BranchAndBound& R, PreviewProblem& pb, int t) {
    int* ord = R.order[t].data();
    std::iota(ord, ord + R.cols, 0);
    std::sort(ord, ord + R.cols,
              [&R](int a, int b) { return R.key[a] < R.key[b] || (R.key[a] == R.key[b] && a < b); });
    long completed = 0;
    for (Eigen::Index j; (j = R.next_rest.fetch_add(1, std::memory_order_relaxed)) < R.cols;) {
      const int k = ord[j];
      if (R.behind(k)) continue;
      const double f = pb.cost_rest(R.partial[k]);
      R.out[k] = f;
      ++completed;
      R.completed(f, f + R.offset[k]);
    }
    return completed;
  }
  // The caller's side of a job: post it (the fields above set), wake the worker if it sleeps.
  std::uint32_t post(Mode m) {
    mode = m;
    const std::uint32_t job = posted.load() + 1;
    posted.store(job);
    wake_if_sleeping(posted, worker_sleeping);
    return job;
  }
  // Then, after its own share: wait for the worker's. Waiting longer than a whole generation
  // takes means the worker lost its core (another process on the machine) in the middle of an
  // evaluation: the next kSerialGenerations generations run serially.
  void wait_for(std::uint32_t job) {
    const auto wait_start = std::chrono::steady_clock::now();
    // `finished` only ever holds the previous job or this one.
    if (!yield_while_equal(finished, job - 1, kJobSpins))
      sleep_until_changed(finished, job - 1, caller_sleeping, kJobTimeout);
    if (std::chrono::steady_clock::now() - wait_start > kStall) serial_left = kSerialGenerations;
  }
  // Sleeps on `word` until it differs from `value`, announcing the sleep in `sleeping` first.
  static void sleep_until_changed(const std::atomic<std::uint32_t>& word, std::uint32_t value,
                                  std::atomic<std::uint32_t>& sleeping,
                                  std::chrono::microseconds timeout) {
    while (word.load() == value) {
      sleeping.store(1);
      if (word.load() == value) futex_wait(word, value, timeout);
      sleeping.store(0);
    }
  }
  // Wakes the peer sleeping on `word` if it announced a sleep (after the store to `word`).
  static void wake_if_sleeping(std::atomic<std::uint32_t>& word,
                               const std::atomic<std::uint32_t>& sleeping) {
    if (sleeping.load()) futex_wake(word);
  }
  void run() {
    std::uint32_t seen = 0;
    for (;;) {
      if (!yield_while_equal(posted, seen, kIdleSpins))
        sleep_until_changed(posted, seen, worker_sleeping, kIdleTimeout);
      if (quit.load()) return;
      seen = posted.load();
      switch (mode) {
        case Mode::kEvaluate:
          done = done_completed = drain(problem);
          break;
        case Mode::kBound:
          done = drain_bounds(*bnb, problem, 1, 2);
          done_completed = 0;
          break;
        case Mode::kComplete:
          done = 0;
          done_completed = drain_rest(*bnb, problem, 1);
      }
      finished.store(seen);
      wake_if_sleeping(finished, caller_sleeping);
    }
  }
  PreviewProblem problem;
  std::atomic<bool> quit{false};
  // Job counter (32 bits: a futex word): posted by the caller, finished here.
  std::atomic<std::uint32_t> posted{0}, finished{0};
  // A thread about to sleep on its counter: the worker on `posted`, the caller on `finished`.
  std::atomic<std::uint32_t> worker_sleeping{0}, caller_sleeping{0};
  std::atomic<Eigen::Index> next{0};  // the next unclaimed column of the job
  const double* data = nullptr;
  Eigen::Index rows = 0, stride = 0, cols = 0;
  double* out = nullptr;
  Mode mode = Mode::kEvaluate;
  BranchAndBound* bnb = nullptr;  // branch and bound's state
  long done = 0;             // columns the worker evaluated or bounded in its last job
  long done_completed = 0;   // columns it evaluated in full
  int serial_left = 0;  // generations still to run serially after a stall (caller's thread)
  std::thread thread;  // last: starts after the members above exist
};

PreviewProblem::~PreviewProblem() = default;

void PreviewProblem::set_threads(int threads) {
  if (threads >= 2 && !worker_) worker_ = std::make_unique<Worker>(*this);
  if (threads < 2) worker_.reset();
}

void PreviewProblem::evaluate_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> f) {
  const Eigen::Index n = X.cols();
  Worker* const w = worker_.get();
  if (!w || n < 2 || w->serial_left > 0) {
    if (w && w->serial_left > 0) --w->serial_left;
    for (Eigen::Index k = 0; k < n; ++k) f(k) = evaluate(X.col(k));
    return;
  }
  // Both threads claim columns until none is left (Worker::drain).
  w->problem.set_start(start_);
  w->problem.set_command(command_);
  w->data = X.data();
  w->rows = X.rows();
  w->stride = X.outerStride();
  w->cols = n;
  w->out = f.data();
  w->next.store(0, std::memory_order_relaxed);
  const std::uint32_t job = w->post(Worker::Mode::kEvaluate);
  // This thread's evaluations count in evaluate(); the worker's are added below.
  w->drain(*this);
  w->wait_for(job);
  evaluations_ += w->done;
  completed_ += w->done;
}

// Runs a branch-and-bound job (the bounds, or the completions) on both threads as evaluate_batch
// does, with its serial fallback after a stall. Returns how many candidates were bounded, or
// completed, on both.
long PreviewProblem::run_bnb_job(bool bounds) {
  BranchAndBound& R = *bnb_;
  Worker* const w = worker_.get();
  if (!w || R.cols < 2 || w->serial_left > 0) {
    if (w && w->serial_left > 0 && !bounds) --w->serial_left;  // one per generation
    return bounds ? Worker::drain_bounds(R, *this, 0, 1) : Worker::drain_rest(R, *this, 0);
  }
  if (bounds) {
    w->problem.set_start(start_);
    w->problem.set_command(command_);
  }
  w->bnb = &R;
  const std::uint32_t job = w->post(bounds ? Worker::Mode::kBound : Worker::Mode::kComplete);
  const long mine = bounds ? Worker::drain_bounds(R, *this, 0, 2) : Worker::drain_rest(R, *this, 0);
  w->wait_for(job);
  return mine + (bounds ? w->done : w->done_completed);
}

bool PreviewProblem::bound_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> lower) {
  if (!bnb_) bnb_ = std::make_unique<BranchAndBound>();
  BranchAndBound& R = *bnb_;
  R.prepare_bounds(X.cols());
  R.data = X.data();
  R.rows = X.rows();
  R.stride = X.outerStride();
  R.out = lower.data();
  evaluations_ += run_bnb_job(true);
  return true;
}

void PreviewProblem::complete_batch(const Eigen::Ref<const VecX>& offset, int mu,
                                    Eigen::Ref<VecX> f) {
  BranchAndBound& R = *bnb_;
  R.prepare_rest(mu);
  const double inf = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < R.cols; ++k) {
    f(k) = R.bound[k];
    const double key = R.bound[k] + offset(k);
    R.key[k] = std::isnan(key) ? inf : key;  // NaN ranks worst (and keeps the sort valid)
  }
  R.offset = offset.data();
  R.out = f.data();
  completed_ += run_bnb_job(false);
}

CostBreakdown PreviewProblem::breakdown(const Eigen::Ref<const VecX>& x) {
  CostBreakdown b;
  cost<true>(x, &b);
  return b;
}

// The total (9) of the terms in `pc`: monotone in each, so a part of the violations gives a lower
// bound of the total with them all.
double PreviewProblem::total_cost(const PartialCost& pc) const {
  return c_.velocity * pc.velocity + c_.cot * pc.cot + c_.terrain * pc.terrain +
         c_.cop.cost(std::sqrt(pc.cop_v2)) + c_.model.cost(std::sqrt(pc.model_v2)) +
         c_.terrain_boundary.cost(std::sqrt(pc.terrain_v2)) + c_.reach.cost(std::sqrt(pc.reach_v2));
}

// The cost (9) as far as the rollout (2)-(3) of x decides it: the CoP (13) and model (14)
// constraints, the MCoT (11), the velocity (10), the foothold costs (12) with their excess over
// the threshold, the foothold region and the reach box. The other terms only add to the squared
// violations (cost_rest), and total_cost is monotone in each part, so this is a lower bound.
double PreviewProblem::cost_bound(const Eigen::Ref<const VecX>& x, PartialCost& pc) {
  preview::rollout(p_, start_, heading_, x, work_);
  const double cy = heading_.c, sy = heading_.s;
  const double r = p_.stability_margin;
  const double h = p_.body_height;
  pc.total_time = pc.cot = pc.terrain = 0.0;
  pc.cop_v2 = pc.model_v2 = pc.terrain_v2 = pc.reach_v2 = 0.0;
  pc.max_td = 0.0;
  pc.min_margin = std::numeric_limits<double>::infinity();
  std::array<double, 4> margins;

  for (int i = 0; i < kNumSlots; ++i) {
    const preview::PhaseRollout& ph = work_[i];
    PhaseSummary& sum = pc.phases[i];
    sum.duration = ph.duration;
    sum.swing = ph.swing;
    sum.foothold_cost = 0.0;
    if (ph.duration <= 1e-9) continue;
    sum.com_start = ph.start.com_pos.head<2>();
    sum.com_end = ph.end.com_pos.head<2>();
    if (ph.swing >= 0) sum.foothold = ph.feet_end[ph.swing];
    pc.total_time += ph.duration;
    FootArray<bool> stance{true, true, true, true};
    if (ph.swing >= 0) stance[ph.swing] = false;

    // (13): the CoP at the start and the end of the phase inside the support polygon shrunk by
    // r (the linear CoP then stays inside: the polygon is convex). The first phase's start CoP
    // is the current one and is not checked (as the authors).
    const preview::SupportEdges support(ph.feet_start, stance);
    for (int e = (i == 0 ? 1 : 0); e < 2; ++e) {
      const Vec2 q = (e == 0 ? ph.start.cop : ph.end.cop).head<2>();
      const int n = support.margins(q, margins);
      for (int k = 0; k < n; ++k) {
        pc.min_margin = std::min(pc.min_margin, margins[k]);
        if (margins[k] < r) pc.cop_v2 += (r - margins[k]) * (r - margins[k]);
      }
    }

    // (14): the pendulum vector x − p at the end of the phase: length and lean per axis.
    const Vec2 d = ph.end.com_pos.head<2>() - ph.end.cop.head<2>();
    const double len = std::sqrt(h * h + d.squaredNorm());
    if (len > c_.max_pendulum_length)
      pc.model_v2 += (len - c_.max_pendulum_length) * (len - c_.max_pendulum_length);
    const double dx_h = cy * d.x() + sy * d.y(), dy_h = -sy * d.x() + cy * d.y();
    // (atan only past the bound: tan is monotonic, tan_max_lean_ = tan(max_lean).)
    for (double ratio : {std::abs(dx_h) / h, std::abs(dy_h) / h})
      if (ratio > tan_max_lean_) {
        const double lean = std::atan(ratio);
        if (lean > c_.max_lean) pc.model_v2 += (lean - c_.max_lean) * (lean - c_.max_lean);
      }

    // (11): point-mass MCoT of the phase, K / (m g d) = ½‖ẋ‖² / (g d).
    const double dist =
        std::max((ph.end.com_pos.head<2>() - ph.start.com_pos.head<2>()).norm(), 0.01);
    pc.cot += 0.5 * ph.end.com_vel.head<2>().squaredNorm() / (p_.gravity * dist);

    // (12) and the terrain boundary: the cost of the new foothold; above the threshold (80 % of
    // the maximum) it is a soft-constraint violation (its distance to a cheap cell: below).
    const Vec2 c = ph.end.com_pos.head<2>();
    if (ph.swing >= 0) {
      const Vec2& f = ph.feet_end[ph.swing];
      // The foothold region (34 × 28 cm, Fig. 7) around the stance frame of the touch-down CoM:
      // a bound of the variables for the authors' footshift, a reach violation for the step.
      if (p_.foothold_variable == preview::PreviewParams::FootholdVariable::kLiftoff)
        pc.reach_v2 += preview::region_excess(p_, static_cast<Foot>(ph.swing), c, f, heading_)
                           .squaredNorm();
      // The cost of the foot's footprint: the highest over its centre and ±footprint in x and y
      // (ours: the foot sphere's radius plus the swing's tracking error lands it there).
      const double e = c_.footprint;
      double tc = terrain_.cost(f.x(), f.y());
      if (e > 0.0)
        for (const Vec2& o : {Vec2(e, 0), Vec2(-e, 0), Vec2(0, e), Vec2(0, -e)})
          tc = std::max(tc, terrain_.cost(f.x() + o.x(), f.y() + o.y()));
      sum.foothold_cost = tc;
      pc.terrain += tc;
      pc.max_td = std::max(pc.max_td, tc);
      if (tc > c_.terrain_threshold)
        pc.terrain_v2 += (tc - c_.terrain_threshold) * (tc - c_.terrain_threshold);
    }
    // Leg reach (ours): every foot at the phase end within a box around its stance-frame point
    // (the foothold region bounds only the touch-down; the body keeps moving afterwards).
    for (int l = 0; l < kNumLegs; ++l) {
      const Vec2 w = ph.feet_end[l] - c;
      const Vec2 off = Vec2(cy * w.x() + sy * w.y(), -sy * w.x() + cy * w.y()) - p_.stance[l];
      for (int a = 0; a < 2; ++a) {
        const double v = std::abs(off[a]) - c_.reach_box[a];
        if (v > 0) pc.reach_v2 += v * v;
      }
    }
  }

  // (10): the average velocity over the horizon against the command.
  const Vec2 travel = work_[kNumSlots - 1].end.com_pos.head<2>() - start_.com_pos.head<2>();
  const Vec2 avg = pc.total_time > 0 ? Vec2(travel / pc.total_time) : Vec2::Zero();
  pc.velocity = (command_ - avg).squaredNorm();
  return total_cost(pc);
}

// The rest of (9) after cost_bound, from its PartialCost: the terrain boundary's distance term and
// shin keep-out, the HFE ranges and the shins along the predicted trunk poses (4)-(7). Returns
// the cost.
double PreviewProblem::cost_rest(PartialCost& pc) const {
  const double cy = heading_.c, sy = heading_.s;
  // Ground under each foot (the start of its shin): the start feet are sphere centres; a new
  // foothold's ground is looked up at its touch-down below.
  std::array<double, kNumLegs> ground_z;
  for (int l = 0; l < kNumLegs; ++l) ground_z[l] = start_.feet[l].z() - p_.foot_radius;
  // The feet (sphere centres) and the trunk attitude at each phase end, as append_phase will
  // execute them: the hips, and so the knees of the shin keep-out, follow the trunk's pitch and
  // height (on the stairs a pitched-up trunk lowers the hind hips and pushes their knees forward).
  FootArray<Vec3> feet3 = start_.feet;
  Vec3 rpy = start_.rpy;
  double com_z = start_.com_pos.z();
  const Vec2 heading(cy, sy);
  double& terrain_v2 = pc.terrain_v2;
  double& reach_v2 = pc.reach_v2;
  // An upper bound of the terrain's height along the segment a–b (TerrainModel::max_height over
  // its box, a nanometre wider for the rounding of the points on it).
  auto top_between = [this](const Vec2& a, const Vec2& b) {
    return terrain_.max_height(std::min(a.x(), b.x()) - 1e-9, std::min(a.y(), b.y()) - 1e-9,
                               std::max(a.x(), b.x()) + 1e-9, std::max(a.y(), b.y()) + 1e-9);
  };

  for (int i = 0; i < kNumSlots; ++i) {
    const PhaseSummary& ph = pc.phases[i];
    if (ph.duration <= 1e-9) continue;
    const Vec3 liftoff = ph.swing >= 0 ? feet3[ph.swing] : Vec3::Zero();
    if (ph.swing >= 0) {
      const Vec2& f = ph.foothold;
      if (ph.foothold_cost > c_.terrain_threshold) {
        // A foothold above the threshold also violates by its distance to the nearest cheap
        // cell (ours): a direction out of a plateau, weighted so that a centimetre outweighs the
        // cost terms' differences between the candidates.
        const double dist =
            c_.distance_gain * terrain_.distance_to_cheap(f.x(), f.y(), c_.terrain_threshold,
                                                          kCheapStep, kCheapRange);
        terrain_v2 += dist * dist;
      }
      // Touch-down shin keep-out (ours, see CostParams): the terrain on the shin's side of the
      // new foothold (ahead of a hind foot, behind a front one) rises at most shin_step.
      const double z0 = terrain_.height(f.x(), f.y());
      ground_z[ph.swing] = z0;
      feet3[ph.swing] =
          Vec3(f.x(), f.y(),
               (std::isfinite(z0) ? z0 : feet3[ph.swing].z() - p_.foot_radius) + p_.foot_radius);
      // (Skipped where the terrain along the three samples, TerrainModel::max_height, rises
      // no more than shin_step: then none of them does.)
      const double side = ph.swing >= idx(Foot::LH) ? 1.0 : -1.0;
      const double s1 = side * c_.shin_length / 3.0, s3 = side * c_.shin_length;
      const double top = std::isfinite(z0) ? top_between(f + s1 * heading, f + s3 * heading) : 0.0;
      for (int k = 1; k <= 3 && std::isfinite(z0) && top - z0 - c_.shin_step > 0.0; ++k) {
        const double rise = touchdown_shin_rise(terrain_, c_, ph.swing, f, z0, cy, sy, k);
        if (rise > 0.0) terrain_v2 += rise * rise;
      }
    }

    // Shin keep-out (ours, see CostParams): every foot's shin, foot → knee, above the terrain,
    // with the knee from the predicted trunk pose.
    const Vec2 c = ph.com_end;
    const double t_move = ph.swing >= 0 ? ph.duration - p_.load_transfer : ph.duration;
    const preview::PreviewParams::TrunkEnd trunk = p_.trunk_end(feet3, c, rpy, t_move, heading);
    const Mat3& R = trunk.R;
    const Vec3 com3(c.x(), c.y(), trunk.com_z);
    // HFE inside its range (ours): the thigh (hip → knee) in the trunk frame between the range's
    // directions; cross2(a, b) = a_x b_z − a_z b_x = |a||b| sin(angle b → a). A front leg folds
    // to its 1.22 rad limit under a trunk too low above a higher foothold, a hind leg swinging
    // down a step reaches −1.22 rad (measured on the stairs and the pallet).
    auto hfe_check = [&](int l, const Mat3& Rb, const Vec3& hip, const Vec3& knee, bool swing) {
      const Vec3 t = Rb.transpose() * (knee - hip);
      const Vec2& lo = hfe_limit_dir_[l][swing ? 2 : 0];
      const Vec2& hi = hfe_limit_dir_[l][swing ? 3 : 1];
      const double below = lo.x() * t.z() - lo.y() * t.x();  // > 0: past the lower end
      const double above = t.x() * hi.y() - t.z() * hi.x();  // > 0: past the upper end
      if (below > 0.0) reach_v2 += below * below;
      if (above > 0.0) reach_v2 += above * above;
    };
    // The swing leg along its path (the plan::SwingTrajectory append_phase builds, with the
    // configured step height) at fractions of the swing, with the trunk between its phase-start
    // and phase-end poses (CoM xy linear in time, height quintic, attitude cubic).
    if (ph.swing >= 0 && t_move > 1e-9) {
      const plan::SwingTrajectory path(liftoff, feet3[ph.swing], t_move, p_.step_height);
      for (double tau : kSwingChecks) {
        const Vec3 foot = path.pos(tau * t_move);
        const double sz =
            tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);  // height quintic
        const double a = tau * t_move / ph.duration;  // the CoM's share of the phase
        const Vec2 com_xy = ph.com_start + a * (c - ph.com_start);
        const double att = tau * tau * (3.0 - 2.0 * tau);
        const Vec3 rpy_t = rpy + att * (trunk.rpy - rpy);
        const Mat3 Rt = rpy_to_matrix(rpy_t.x(), rpy_t.y(), cy, sy);
        const Vec3 com_t(com_xy.x(), com_xy.y(), com_z + sz * (trunk.com_z - com_z));
        const Vec3 hip = com_t + Rt * p_.hip_from_com[ph.swing];
        hfe_check(ph.swing, Rt, hip, p_.knee(ph.swing, hip, foot, heading), true);
      }
    }
    rpy = trunk.rpy;
    com_z = trunk.com_z;
    // The four hips and knees first: independent square-root chains the CPU overlaps.
    FootArray<Vec3> hips, knees;
    for (int l = 0; l < kNumLegs; ++l) {
      hips[l] = com3 + R * p_.hip_from_com[l];
      knees[l] = p_.knee(l, hips[l], feet3[l], heading);
    }
    for (int l = 0; l < kNumLegs; ++l) {
      if (!std::isfinite(ground_z[l])) continue;  // unknown: the foothold cost already forbids it
      const Vec3& hip = hips[l];
      const Vec3& knee = knees[l];
      hfe_check(l, R, hip, knee, false);
      const Vec3 shin = knee - feet3[l];
      // The samples and the bisections between them lie on the shin from u = 1/S to 1. Where the
      // terrain under that stretch (TerrainModel::max_height) is no higher than the foot's own
      // ground, every gap is the clearance; if it also lies below the stretch's lowest point by
      // more than the clearance, no sample can fall short: skip them, the cost is the same (ours:
      // the samples were over half of cost_rest's time on the stepping stones; there 87 % of the
      // shins are skipped).
      {
        const Vec3 lo_end = feet3[l] + (1.0 / c_.shin_samples) * shin, hi_end = feet3[l] + shin;
        const double top = top_between(lo_end.head<2>(), hi_end.head<2>());
        if (top <= ground_z[l] + p_.foot_radius &&
            top + c_.shin_clearance + 1e-9 < std::min(lo_end.z(), hi_end.z()))
          continue;
      }
      // Over the foot's own ground the shin rises from the foot: a vertical gap. Over a raised
      // surface (an edge, higher than the foot's ground by more than the foot's radius) the gap
      // is measured across the shin: below a shin inclined by θ it is clearance / cos θ
      // vertically (measured: a stair edge 2.8 cm below a 45° shin touched its 2 cm capsule).
      // (edge_gap on its first use: most samples lie over the foot's own ground, and its two
      // square roots and two divisions were a sixth of cost_rest's time.)
      double edge_gap = -1.0;
      // Where the terrain rises between two samples (an edge towards the knee), the edge is
      // located by two bisections and the shin checked where it crosses it (measured: a stair
      // riser 1 cm past a sample was missed by the samples alone). Where it falls, the lower
      // shin end is the sample before, already checked.
      auto check = [&](double ground, double z) {
        double gap = c_.shin_clearance;
        if (ground > ground_z[l] + p_.foot_radius) {
          if (edge_gap < 0.0) {
            const double cos_t =
                std::max(shin.head<2>().norm() / std::max(shin.norm(), 1e-9), 0.3);
            edge_gap = c_.shin_clearance / cos_t;
          }
          gap = edge_gap;
        }
        const double shortfall = ground + gap - z;
        if (shortfall > 0.0) terrain_v2 += shortfall * shortfall;
      };
      double prev_ground = 0.0, prev_u = 0.0;
      for (int k = 1; k <= c_.shin_samples; ++k) {
        const double u = static_cast<double>(k) / c_.shin_samples;
        const Vec3 q = feet3[l] + u * shin;
        const double ground = terrain_.height(q.x(), q.y());
        check(ground, q.z());
        if (k > 1 && ground > prev_ground + p_.foot_radius) {
          double lo = prev_u, hi = u;
          for (int it = 0; it < 2; ++it) {
            const double mid = 0.5 * (lo + hi);
            const Vec3 m = feet3[l] + mid * shin;
            (terrain_.height(m.x(), m.y()) > prev_ground + p_.foot_radius ? hi : lo) = mid;
          }
          check(ground, feet3[l].z() + lo * shin.z());
        }
        prev_ground = ground;
        prev_u = u;
      }
    }
  }

  return total_cost(pc);
}

template <bool kDetail>
double PreviewProblem::cost(const Eigen::Ref<const VecX>& x, CostBreakdown* detail) {
  ++evaluations_;
  ++completed_;
  cost_bound(x, scratch_);
  const double total = cost_rest(scratch_);
  if constexpr (kDetail) {
    detail->velocity = scratch_.velocity;
    detail->cot = scratch_.cot;
    detail->terrain = scratch_.terrain;
    detail->cop_violation = std::sqrt(scratch_.cop_v2);
    detail->model_violation = std::sqrt(scratch_.model_v2);
    detail->terrain_violation = std::sqrt(scratch_.terrain_v2);
    detail->reach_violation = std::sqrt(scratch_.reach_v2);
    detail->total = total;
    detail->max_touchdown_cost = scratch_.max_td;
    detail->min_cop_margin = scratch_.min_margin;
  }
  return total;
}

// ---------------------------------------------------------------- one cycle

CoupledPlanner::CoupledPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain)
    : params_(params),
      terrain_(terrain),
      problem_(params.preview, params.cost, terrain),
      warm_(preview::kNumVariables, solver_options(params, false)),
      cold_(preview::kNumVariables, solver_options(params, true)),
      repair_(preview::kNumVariables, repair_options(params)),
      shape_(MatX::Identity(preview::kNumVariables, preview::kNumVariables)) {
  problem_.set_threads(params.solver.threads);
}

void CoupledPlanner::reseed(std::uint64_t k) {
  warm_ = optim::CmaEs(preview::kNumVariables, solver_options(params_, false, k));
  cold_ = optim::CmaEs(preview::kNumVariables, solver_options(params_, true, k));
  repair_ = optim::CmaEs(preview::kNumVariables, repair_options(params_, k));
}

CycleResult CoupledPlanner::optimize(const PreviewStart& start, const Vec2& command,
                                     const VecX& x0) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  problem_.set_start(start);
  problem_.set_command(command);
  CycleResult out;
  const long e0 = problem_.evaluations(), c0 = problem_.completed_evaluations();
  // Warm start: the previous solution as the mean (it is indexed by schedule slot, so the
  // receding horizon's shift is implicit), or the heuristic crawl if that is better; small σ.
  const VecX seed = heuristic_seed(params_.preview, start, command, x0);
  // Terrain-aware variants (ours): swing footholds moved onto the nearest cheap cells, before or
  // across an obstacle; the cheapest candidate is the mean.
  const double yaw = start.rpy.z();
  const Vec2 dir =
      command.norm() > 1e-9 ? Vec2(command.normalized()) : Vec2(std::cos(yaw), std::sin(yaw));
  const double limit = 0.5 * params_.cost.terrain_threshold;
  const PreviewParams& pp = params_.preview;
  bool obstacle = false;  // an expensive cell in a foothold region
  const std::array<VecX, 5> candidates = {
      x0, seed, terrain_seed(pp, terrain_, start, seed, dir, limit, false),
      terrain_seed(pp, terrain_, start, seed, dir, limit, true, &obstacle),
      terrain_seed(pp, terrain_, start, x0, dir, limit, false)};
  int best_c = 0;
  double best_f = std::numeric_limits<double>::infinity();
  for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
    const double f = problem_.evaluate(candidates[c]);
    if (f < best_f) {
      best_f = f;
      best_c = c;
    }
  }
  const VecX& mean = candidates[best_c];
  // Covariance carry-over (ours): the slots committed since the last warm run now stand for new
  // phases at the horizon's end, so their rows and columns restart from the identity; the rest
  // keeps the shape that run learned.
  const bool carry = params_.solver.carry_covariance && shape_slot_ >= 0;
  if (carry) reset_slots(shape_, shape_slot_, start.slot);
  const optim::CmaEsResult& warm =
      carry ? warm_.minimize(problem_, mean, shape_) : warm_.minimize(problem_, mean);
  if (params_.solver.carry_covariance) {
    // Normalized to trace n (the shape, not the step size: σ restarts at sigma_warm). A
    // degenerate covariance (never seen; a guard) falls back to the identity.
    shape_ = warm_.covariance();
    const double trace = shape_.trace();
    if (std::isfinite(trace) && trace > 0.0 && shape_.allFinite())
      shape_ *= preview::kNumVariables / trace;
    else
      shape_.setIdentity();
    shape_slot_ = start.slot;
  }
  out.work.warm += warm.evaluations;
  out.x = warm.best_x;
  out.cost = problem_.breakdown(out.x);
  {
    // CMA-ES never evaluates its mean: keep the start point if no sample beat it.
    const CostBreakdown b = problem_.breakdown(mean);
    if (b.total < out.cost.total) {
      out.x = mean;
      out.cost = b;
    }
  }
  if (!out.cost.feasible()) {
    ++out.work.warm_infeasible;
    // Cold retry: large σ and IPOP restarts, from the same mean; keep the better.
    out.retried = true;
    const VecX cx = retry(out.x, start, dir, out.work.cold, out.work);
    ++out.work.cold_runs;
    const CostBreakdown b = problem_.breakdown(cx);
    if ((b.feasible() && !out.cost.feasible()) || b.total < out.cost.total) {
      out.x = cx;
      out.cost = b;
    }
  }
  // An expensive cell in a foothold region (ours): a one-cycle horizon prefers shuffling before a
  // gap or an edge to the costlier cycle that steps across it (MCoT of the faster CoM), and
  // shuffling leads into states from which no cycle steps across. Optimize from the forward seed
  // too and keep its solution if it is feasible and steps further along the course (sum of the
  // new footholds along `dir`) by forward_margin. Skipped when the warm solution is feasible and
  // already steps forward_skip_lead further than the forward seed (it is not shuffling; measured
  // on stairs, stones and gap25 at seed 1: none of 55 such forward solutions was taken).
  auto advance = [&](const VecX& x) {
    problem_.evaluate(x);
    double a = 0.0;
    for (const preview::PhaseRollout& ph : problem_.last_rollout())
      if (ph.swing >= 0 && ph.duration > 1e-9) a += ph.feet_end[ph.swing].dot(dir);
    return a;
  };
  const SolverParams& sp = params_.solver;
  if (obstacle && out.cost.feasible() &&
      advance(out.x) >= advance(candidates[3]) + sp.forward_skip_lead) {
    ++out.work.forward_skipped;
  } else if (obstacle) {
    const optim::CmaEsResult& fw = warm_run_from(candidates[3]);
    out.work.forward += fw.evaluations;
    ++out.work.forward_runs;
    VecX fx = fw.best_x;
    CostBreakdown fb = problem_.breakdown(fx);
    const bool forward_retried = !fb.feasible();
    if (forward_retried) {
      fx = retry(fx, start, dir, out.work.forward_cold, out.work);
      ++out.work.forward_cold_runs;
      fb = problem_.breakdown(fx);
    }
    if (fb.feasible() &&
        (!out.cost.feasible() || advance(fx) > advance(out.x) + sp.forward_margin)) {
      out.x = fx;
      out.cost = fb;
      ++out.work.forward_taken;
      out.work.forward_retry_taken += forward_retried ? 1 : 0;
    }
  }
  out.feasible = out.cost.feasible();
  out.evaluations = problem_.evaluations() - e0;
  out.work.completed = problem_.completed_evaluations() - c0;
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

VecX CoupledPlanner::retry(const VecX& from, const PreviewStart& start, const Vec2& dir,
                           long& evaluations, CycleWork& work) {
  // Repair (ours): on the stones and the gap most infeasible solutions have a touch-down at cost
  // 1.0 a few centimetres off a cheap cell (the distance term is too weak a pull to bring it back,
  // CostParams::distance_gain), on the stairs a hind foot just before a riser (the touch-down
  // shin check). Those footholds move to the nearest cheap cell of their region clear of that
  // check (terrain_seed, as the warm start's variants), and a warm run refines from there. Plan
  // only, seeds 1-9: it ends feasible in 144 of 168 such retries on the stones, 51 of 71 on gap25
  // and 33 of 43 on the stairs, at 2880 evaluations against the cold search's ~14 k. A solution
  // infeasible for another reason (a shin at a phase end, an HFE) goes to the cold search.
  if (params_.solver.retry_repair) {
    const VecX repaired =
        terrain_seed(params_.preview, terrain_, start, from, dir,
                     0.5 * params_.cost.terrain_threshold, false, nullptr,
                     params_.solver.repair_extent, &params_.cost);
    if (repaired != from) {
      ++work.repair_runs;
      const CostBreakdown at = problem_.breakdown(repaired);
      const optim::CmaEsResult& run = params_.solver.carry_covariance
                                          ? repair_.minimize(problem_, repaired, shape_)
                                          : repair_.minimize(problem_, repaired);
      evaluations += run.evaluations;
      const CostBreakdown best = problem_.breakdown(run.best_x);
      // (CMA-ES never evaluates its mean: the repaired point itself may be the better.)
      if (at.feasible() || best.feasible()) {
        ++work.repair_feasible;
        return at.total < best.total ? repaired : VecX(run.best_x);
      }
    }
  }
  // A search over the whole box (σ_cold) finds a feasible region in 100-300 generations and
  // then refines it slowly (stones: its best cost ~15 → ~3 over the next 100 generations); a
  // warm run (small σ, this cycle's warm-run shape) refines faster. With retry_polish the cold
  // run stops at its first feasible sample (solver_options: f_target), the warm run polishes
  // from there.
  const optim::CmaEsResult& cold = cold_.minimize(problem_, from);
  evaluations += cold.evaluations;
  if (!params_.solver.retry_polish || cold.reason != optim::CmaEsStop::kTargetReached)
    return cold.best_x;
  // (cold_ and warm_ keep their own results: `cold` stays valid.)
  const optim::CmaEsResult& polish = warm_run_from(cold.best_x);
  evaluations += polish.evaluations;
  return polish.best_f < cold.best_f ? polish.best_x : cold.best_x;
}

const optim::CmaEsResult& CoupledPlanner::warm_run_from(const VecX& x0) {
  // With carry_covariance it samples from this cycle's warm-run shape.
  return params_.solver.carry_covariance ? warm_.minimize(problem_, x0, shape_)
                                         : warm_.minimize(problem_, x0);
}

// ---------------------------------------------------------------- receding horizon

RecedingPlanner::RecedingPlanner(const CoupledParams& params, const terrain::TerrainModel& terrain,
                                 const PreviewStart& start, const Vec2& goal)
    : terrain_(terrain), planner_(params, terrain), state_(start), goal_(goal) {
  x_ = params.preview.nominal();
  const Vec2 d = goal - start.com_pos.head<2>();
  if (d.norm() > 1e-9) course_dir_ = d.normalized();
  t0_ = start.t;
  last_commit_start_ = start.t;
  cop_path_.emplace_back(start.t, start.cop);
}

void RecedingPlanner::commit(const preview::PhaseRollout& ph) {
  const double t = state_.t;
  if (ph.duration > 1e-9) {
    last_commit_start_ = t;
    std::vector<Vec2> poly;
    for (int k : {idx(Foot::LF), idx(Foot::RF), idx(Foot::RH), idx(Foot::LH)})
      if (k != ph.swing) poly.push_back(state_.feet[k].head<2>());
    polygons_.push_back(std::move(poly));
  }
  preview::append_phase(planner_.params().preview, terrain_, ph, state_, plan_);
  if (ph.duration > 1e-9) {
    cop_path_.emplace_back(state_.t, state_.cop);
    if (ph.swing >= 0) {
      const Vec3& f = state_.feet[ph.swing];
      touchdowns_.push_back({state_.t - planner_.params().preview.load_transfer,
                             static_cast<Foot>(ph.swing), f, terrain_.cost(f.x(), f.y())});
    }
  }
}

void RecedingPlanner::rest(const Vec2& target, double duration) {
  committed_count_ = 0;
  last_commit_start_ = state_.t;
  std::vector<Vec2> poly;
  for (int k : {idx(Foot::LF), idx(Foot::RF), idx(Foot::RH), idx(Foot::LH)})
    poly.push_back(state_.feet[k].head<2>());
  polygons_.push_back(std::move(poly));
  preview::append_rest_phase(planner_.params().preview, target, duration, state_, plan_);
  cop_path_.emplace_back(state_.t, state_.cop);
}

bool RecedingPlanner::step() {
  if (done_) return false;
  const CoupledParams& P = planner_.params();
  const Vec2 com = state_.com_pos.head<2>();
  const Vec2 to_goal = goal_ - com;
  // At the goal: four feet down, the CoM to rest at the goal (inside the support polygon).
  if (to_goal.norm() < P.goal_tolerance || to_goal.dot(course_dir_) < P.goal_tolerance) {
    rest(goal_, P.stop_duration);
    done_ = true;
    return false;
  }
  if (state_.t - t0_ > P.max_course_time) {
    rest(com, P.stop_duration);
    done_ = failed_ = true;
    return false;
  }
  // From rest, a linear CoP cannot put the CoP inside the next support triangle and keep the
  // cart-table bounded in one phase; launch first (ours, as the scripted crawl): a four-foot phase
  // whose CoP steps back to p_a at once and then moves linearly to the target p_b, with p_a such
  // that the divergent component ξ ends on p_b: c0 = p_a + (p_b − p_a)(1 − e^{−ωT})/(ωT).
  if (state_.com_vel.head<2>().norm() < 1e-9 && state_.com_acc.head<2>().norm() < 1e-9) {
    FootArray<Vec2> f;
    for (int i = 0; i < kNumLegs; ++i) f[i] = state_.feet[i].head<2>();
    // The launch ends where the next swing needs the CoP; it stands in for a stance slot.
    int next = state_.slot;
    while (!Layout::is_swing(next)) next = (next + 1) % kNumSlots;
    const int prev = (next + kNumSlots - 1) % kNumSlots;
    const Vec2 pb = cop_target(prev, f);
    const double T = P.launch_duration;
    const double wT = std::sqrt(P.preview.gravity / P.preview.body_height) * T;
    const double k = (1.0 - std::exp(-wT)) / wT;
    const Vec2 pa = (com - k * pb) / (1.0 - k);
    preview::PhaseRollout ph;
    ph.slot = prev;
    ph.swing = -1;
    ph.duration = T;
    ph.cop_shift = pb - pa;
    ph.feet_start = ph.feet_end = f;
    state_.cop = pa;
    cop_path_.emplace_back(state_.t, pa);
    commit(ph);
    return true;
  }
  // The user command (10): along the course (start → goal) at the commanded speed, slowing
  // down on approach, and back onto the course line (ours: the planner otherwise walks around
  // an obstacle whose edges cost more than the floor beside it).
  const Vec2 perp(-course_dir_.y(), course_dir_.x());
  double along = std::clamp(to_goal.dot(course_dir_) / P.approach_time, -P.speed, P.speed);
  // Command feedback (ours): at cruise, the command is scaled by the ratio of the planner's
  // command to the committed speed over the last committed cycle.
  if (P.max_speed_correction > 0.0 && committed_count_ == kNumSlots && along >= P.speed) {
    double travel = 0.0, commanded = 0.0;
    for (const Committed& c : committed_) {
      travel += c.travel;
      commanded += c.commanded;
    }
    if (travel > 1e-3 && commanded > 0.0)
      along = P.speed * std::clamp(commanded / travel, 1.0 - P.max_speed_correction,
                                   1.0 + P.max_speed_correction);
  }
  command_along_ = along;
  const double across = std::clamp(to_goal.dot(perp) / P.approach_time, -P.speed, P.speed);
  const Vec2 command = along * course_dir_ + across * perp;

  last_cycle_ = planner_.optimize(state_, command, x_);
  // A cautious cycle before a hold (ours): if no cycle at the commanded speed is feasible, one at
  // half the speed, then one in place. A one-cycle horizon can steer into states from which the
  // full-speed cycle (a long step across a gap) is out of reach while a shorter one that brings
  // the feet back under the body still is; holding there would replan the same state again.
  for (double scale : {0.5, 0.0}) {
    if (last_cycle_.feasible) break;
    CycleResult slow = planner_.optimize(state_, scale * command, x_);
    slow.seconds += last_cycle_.seconds;
    slow.evaluations += last_cycle_.evaluations;
    slow.work.add(last_cycle_.work);
    ++slow.work.slow_cycles;
    slow.retried = true;
    last_cycle_ = std::move(slow);
  }
  const CycleResult& res = last_cycle_;
  cycle_seconds_.push_back(res.seconds);
  cycle_evals_.push_back(res.evaluations);
  work_.add(res.work);
  retries_ += res.retried ? 1 : 0;
  if (!res.feasible) {
    // Never execute an infeasible plan: hold (four feet down, CoM to rest inside the polygon),
    // then replan from rest; give up after max_holds in a row.
    ++infeasible_;
    ++holds_;
    ++holds_total_;
    planner_.reseed(static_cast<std::uint64_t>(holds_total_));
    // Rest where the four feet are in the stance frame (ours): the cycle from rest then starts
    // from the nominal posture, not from the sideways sway of the phase that failed.
    Vec2 nominal_com = Vec2::Zero();
    const double yaw = state_.rpy.z();
    for (int i = 0; i < kNumLegs; ++i)
      nominal_com += 0.25 * (state_.feet[i].head<2>() - shift_to_world(P.preview.stance[i], yaw));
    rest(nominal_com, P.hold_duration);
    if (holds_ > P.max_holds) {
      done_ = failed_ = true;
      return false;
    }
    return true;
  }
  holds_ = 0;
  x_ = res.x;
  // Commit the first phase(s); a zero-duration phase takes the next one with it.
  preview::Rollout ro = planner_.problem().last_rollout();
  planner_.problem().set_start(state_);
  planner_.problem().evaluate(x_);
  ro = planner_.problem().last_rollout();
  int committed = 0;
  for (int i = 0; i < kNumSlots && committed < P.commit_phases; ++i) {
    const Vec2 from = state_.com_pos.head<2>();
    commit(ro[i]);
    if (ro[i].duration > 1e-9) {
      ++committed;
      std::rotate(committed_.begin(), committed_.begin() + 1, committed_.end());
      committed_.back() = {(state_.com_pos.head<2>() - from).dot(course_dir_),
                           command_along_ * ro[i].duration};
      committed_count_ = std::min(committed_count_ + 1, kNumSlots);
    }
  }
  return true;
}

double RecedingPlanner::steady_speed() const {
  if (touchdowns_.size() <= 8u) return 0.0;
  const double ta = touchdowns_[3].t, tb = touchdowns_[touchdowns_.size() - 4].t;
  plan::Reference a, b;
  plan_.sample(ta, a);
  plan_.sample(tb, b);
  return (b.com_pos - a.com_pos).head<2>().dot(course_dir_) / (tb - ta);
}

void RecedingPlanner::plan_all() {
  while (step()) {
  }
}

// ---------------------------------------------------------------- reference source

CoupledReferenceSource::CoupledReferenceSource(const CoupledParams& params,
                                               const terrain::TerrainModel& terrain,
                                               const PreviewStart& start, const Vec2& goal)
    : planner_(params, terrain, start, goal) {
  // The first phase is planned before the robot moves.
  planner_.step();
}

void CoupledReferenceSource::reference(const RobotState& state, plan::Reference& ref) {
  // Plan the next phase as soon as the last committed one starts executing (the optimization
  // runs "while the current phase executes"; simulated time does not wait for it).
  for (int guard = 0; guard < 8 && !planner_.done() && state.t >= planner_.last_commit_start();
       ++guard)
    planner_.step();
  planner_.plan().sample(state.t, ref);
}

bool CoupledReferenceSource::finished(double t) const {
  return planner_.done() && t >= planner_.plan().t_end();
}

}  // namespace quadstep::planners::coupled
