#pragma once
// Generic (μ/μ_w, λ)-CMA-ES with IPOP restarts and box bounds, after N. Hansen, "The CMA
// Evolution Strategy: A Tutorial" (arXiv:1604.00772), Appendix A/B. The coupled planner hands it a
// PreviewProblem (decision vector → cost, Sec. IV-B); the solver itself knows nothing of robots.
//
// Search space. The strategy works in a scaled space s, x = offset + scale ⊙ s. With box bounds
// and scale_to_bounds (the authors' libcmaes linScalingStrategy) each coordinate's box maps to
// [0, 10], so σ is a fraction of the box (σ = 0.85 in the authors' setting, ref. §2.3). Without
// bounds, `scaling` (default ones) sets the per-coordinate scale.
//
// Box bounds: repair by projection plus an adaptive quadratic penalty (Hansen et al. 2009, "A
// method for handling uncertainty in evolutionary optimization...", boundary handling). Each
// sample s_k is projected onto the box, the objective is evaluated at the (feasible) projection,
// and the ranking uses f(proj(s_k)) + Σ_i γ_i (s_ki − proj_i)² / ξ_i. The unrepaired samples
// drive the update. γ_i starts at 2·median(IQR of f) / (σ²·mean(C_ii)) and grows by 1.1^max(1,
// μ_eff/(10n)) per generation while the mean sits outside coordinate i's bound by more than
// 3σ√C_ii·max(1, √n/μ_eff); ξ_i = exp(0.9(ln C_ii − mean ln C_jj)). Every point handed to the
// objective is inside the box, and the reported best is feasible.
//
// Allocation: everything is sized at construction for λ0 (and, if preallocate_restarts, for the
// largest IPOP λ). ask/tell/step allocate nothing; restart() may allocate when λ outgrows the
// buffers, and only then. Up to kSmallDimension (32) variables C is decomposed by Eigen's
// SelfAdjointEigenSolver on matrices with that compile-time maximum size, whose Householder
// workspace then lives on the stack; above it by a cyclic Jacobi written for this class (on
// dynamic-size matrices Eigen's solver allocates that workspace on every call). Samples come from
// optim::Xoshiro256PlusPlus and optim::ZigguratNormal (random.h).
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "quadstep/core/types.h"
#include "quadstep/optim/random.h"

namespace quadstep::optim {

// The problem: a scalar objective to minimize. Non-finite values rank worst.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual double evaluate(const Eigen::Ref<const VecX>& x) = 0;
  // f(k) = evaluate(X.col(k)) for every column: one CMA-ES generation. An objective may
  // override it to evaluate the columns in parallel (the results must not depend on that).
  virtual void evaluate_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> f) {
    for (Eigen::Index k = 0; k < X.cols(); ++k) f(k) = evaluate(X.col(k));
  }
  // Branch and bound (CmaEsOptions::branch_and_bound), two calls per generation. bound_batch:
  // a lower bound lower(k) ≤ evaluate(X.col(k)) of every column, or false when the objective has
  // none (step() then calls evaluate_batch). complete_batch, for the columns of the last
  // bound_batch: f(k) = evaluate(X.col(k)) for every candidate among the μ smallest f + offset
  // and for the smallest f; any other f(k) may be a lower bound b ≤ evaluate(X.col(k)) with
  // b + offset(k) above the μ-th smallest exact f + offset and b above the smallest exact f (the
  // rest of such an evaluation can be skipped: the update reads only that head).
  virtual bool bound_batch(const Eigen::Ref<const MatX>& X, Eigen::Ref<VecX> lower) {
    (void)X;
    (void)lower;
    return false;
  }
  virtual void complete_batch(const Eigen::Ref<const VecX>& offset, int mu, Eigen::Ref<VecX> f) {
    (void)offset;
    (void)mu;
    (void)f;
  }
};

struct CmaEsOptions {
  // Offspring per generation; <= 0 picks Hansen's default 4 + ⌊3 ln n⌋.
  int lambda = -1;
  // Parents μ = max(1, ⌊λ·parent_fraction⌋), recombined with log-decreasing weights (Hansen's
  // tutorial: λ/2, the default). Under branch_and_bound only the μ best are evaluated in full, so
  // fewer parents also mean fewer full evaluations a generation. In (0, 1].
  double parent_fraction = 0.5;
  // Initial step size in the scaled space.
  double sigma0 = 0.5;
  std::uint64_t seed = 1;

  // Box bounds in the user space; both empty = unbounded. Infinite entries are allowed only
  // without scale_to_bounds.
  VecX lower;
  VecX upper;
  // Map each bounded coordinate to [0, kScaledRange] (the authors' linScalingStrategy).
  bool scale_to_bounds = true;
  // Per-coordinate scale when not scaling to bounds (empty = ones).
  VecX scaling;

  // Termination. A value <= 0 (or -inf for f_target) disables a criterion.
  long max_evaluations = -1;  // over all restarts
  long max_generations = -1;  // over all restarts
  double f_target = -std::numeric_limits<double>::infinity();
  // TolFun: the best-f range over the last 10 + ⌈30n/λ⌉ generations and the current generation's
  // f range are both below it.
  double f_tolerance = 1e-12;
  // TolX: σ·√C_ii and σ·|p_c,i| below it for every i (scaled space).
  double sigma_tolerance = 1e-12;
  // Condition number of C above which the run stops (Hansen's ConditionCov).
  double condition_limit = 1e14;
  // Smallest number of generations between eigendecompositions of C (0 = Hansen's lazy rule
  // alone, tutorial B.2). A larger gap trades adaptation speed of the sampling for O(n³) work
  // (a short warm-started run with a small λ spends most of its time there).
  long min_eigen_gap = 0;

  // Good enough (ours): once the best f is at or below stagnation_level, stop the whole
  // optimization (no restart) when it improved by at most stagnation_tolerance·|f| over the last
  // stagnation_generations generations. For a penalized problem whose feasible costs lie below
  // the smallest penalty offset, the level says "feasible" and the stop "and no longer improving
  // much". stagnation_generations <= 0 disables it.
  double stagnation_level = -std::numeric_limits<double>::infinity();
  long stagnation_generations = 0;
  double stagnation_tolerance = 1e-2;

  // IPOP: on a run-local stop (TolFun, TolX, condition), restart with λ multiplied by
  // restart_lambda_factor, up to max_restarts times. A restart's mean is uniform in the box when
  // bounded, the start mean otherwise.
  int max_restarts = 0;
  double restart_lambda_factor = 2.0;
  // Size the buffers at construction for the largest restart λ, so restarts never allocate.
  bool preallocate_restarts = false;

  // Branch and bound (ours): with an objective that bounds its costs (Objective::bound_batch),
  // step() first gets every candidate's lower bound, takes the boundary weights' IQR from the
  // bounds instead of the values (the same when the bounds are tight), and lets the objective
  // skip the rest of every candidate the bounds show outside the head (complete_batch). The
  // update reads only that head: the μ best of the ranking, the smallest f, the flat-fitness test
  // (equal values can be bounds only above the head) and TolFun's range, then over the μ best.
  // An objective without bounds is evaluated as usual.
  bool branch_and_bound = false;
};

enum class CmaEsStop {
  kRunning,
  kMaxEvaluations,
  kMaxGenerations,
  kTargetReached,
  kFTolerance,
  kSigmaTolerance,
  kConditionLimit,
  kStagnation,
};

const char* to_string(CmaEsStop reason);

struct CmaEsResult {
  VecX best_x;  // feasible (inside the box)
  double best_f = std::numeric_limits<double>::infinity();
  long evaluations = 0;
  long generations = 0;
  int restarts = 0;
  int final_lambda = 0;
  double final_sigma = 0.0;
  CmaEsStop reason = CmaEsStop::kRunning;
};

class CmaEs {
 public:
  // Side length of the scaled box under scale_to_bounds (Hansen's [0, 10] advice).
  static constexpr double kScaledRange = 10.0;

  CmaEs(int dimension, const CmaEsOptions& options);

  // Full run from x0 (user space): start(x0), then step/restart until a global stop or the last
  // restart ends. Warm start = pass the previous solution as x0. The result stays valid until
  // the next start().
  const CmaEsResult& minimize(Objective& objective, const Eigen::Ref<const VecX>& x0);
  // The same, with the first run sampling from covariance `c0` (scaled space, symmetric positive
  // definite; its lower triangle is read) instead of the identity: a warm start that keeps the
  // shape a previous run learned. Restarts begin from the identity as usual.
  const CmaEsResult& minimize(Objective& objective, const Eigen::Ref<const VecX>& x0,
                              const Eigen::Ref<const MatX>& c0);
  template <typename F>
  requires std::is_invocable_r_v < double, F&, const Eigen::Ref<const VecX>
  & > const CmaEsResult& minimize(F&& f, const Eigen::Ref<const VecX>& x0,
                                  const Eigen::Ref<const MatX>& c0);
  template <typename F>
  requires std::is_invocable_r_v < double, F&, const Eigen::Ref<const VecX>
  & > const CmaEsResult& minimize(F&& f, const Eigen::Ref<const VecX>& x0);

  // --- Generation-level API (ask/tell), for callers that evaluate in their own way. ---
  // Begins a fresh optimization (λ = λ0, restart count 0) from x0 (user space; projected into
  // the box). Allocates nothing when the buffers are already large enough.
  void start(const Eigen::Ref<const VecX>& x0);
  // start(x0) with the covariance `c0` (see minimize). Allocates nothing.
  void start(const Eigen::Ref<const VecX>& x0, const Eigen::Ref<const MatX>& c0);
  // Samples λ candidates; returns them as the columns of an n×λ matrix in the user space,
  // inside the box. Valid until the next ask().
  Eigen::Ref<const MatX> ask();
  // Objective values of the candidates of the last ask(), in column order.
  void tell(const Eigen::Ref<const VecX>& f);
  // ask, evaluate every candidate, tell. Returns the termination state after the generation
  // (kRunning to go on). Never restarts and never allocates.
  CmaEsStop step(Objective& objective);
  // IPOP restart: λ *= restart_lambda_factor, fresh mean, σ, C and paths. Returns false when
  // max_restarts is used up. May allocate when λ outgrows the buffers.
  bool restart();
  // Whether a stop reason ends the whole optimization (budget, target or stagnation) or only one
  // run.
  static bool is_global_stop(CmaEsStop reason);

  int dimension() const { return n_; }
  int lambda() const { return lambda_; }
  int mu() const { return mu_; }  // parents of the current run
  double sigma() const { return sigma_; }
  // Mean in the user space (the unrepaired mean may lie outside the box).
  VecX mean() const;
  // Covariance in the scaled space; its lower triangle is current (the upper one is mirrored
  // only at each eigendecomposition).
  const MatX& covariance() const { return c_; }
  double condition() const;
  CmaEsStop stop_reason() const { return stop_; }
  const CmaEsResult& result() const { return result_; }

 private:
  // Steps and restarts after start() until a global stop or the last restart ends.
  const CmaEsResult& run(Objective& objective);
  // Recompute λ-dependent constants (weights, learning rates) and size buffers.
  void configure(int lambda);
  void reserve(int lambda_capacity);
  void reset_run(const Eigen::Ref<const VecX>& mean_scaled);
  void update_eigensystem();
  // Boundary handling: a generation's fitness scale (IQR of f) into the history; the weights γ
  // from the history; each candidate's penalty Σ γ_i (s_i − proj_i)² / ξ_i into penalty2_.
  void record_fitness_scale(double scale);
  void update_boundary_weights();
  void compute_penalties();
  double iqr_of(const Eigen::Ref<const VecX>& v);
  // The fitness scale (the IQR of `scale_from`) into the history, the weights, the penalties.
  void boundary_penalties(const Eigen::Ref<const VecX>& scale_from);
  bool mean_outside() const;  // the (unrepaired) mean outside the box
  void sort_by_fitness();     // order_ by fit_, ties by index
  CmaEsStop check_termination();
  double to_scaled(int i, double x) const { return (x - offset_(i)) / scale_(i); }

  // --- constant problem data ---
  int n_;
  CmaEsOptions opt_;
  bool bounded_ = false;
  VecX offset_, scale_;  // x = offset + scale ⊙ s
  VecX lo_, hi_;         // bounds in the scaled space
  VecX start_mean_;      // scaled
  int lambda0_;
  int history_capacity_;

  // --- strategy parameters (depend on λ) ---
  int lambda_ = 0, mu_ = 0, capacity_ = 0;
  VecX weights_;  // μ positive weights summing to 1 (capacity-sized)
  double mu_eff_ = 0, c_sigma_ = 0, d_sigma_ = 0, c_c_ = 0, c_1_ = 0, c_mu_ = 0;
  double chi_n_ = 0;    // E‖N(0, I)‖
  long eigen_gap_ = 1;  // generations between eigendecompositions

  // --- state of the current run ---
  VecX m_;  // mean (scaled)
  double sigma_ = 0;
  MatX c_, b_;  // covariance, its eigenvectors
  VecX d_;      // √eigenvalues
  VecX p_sigma_, p_c_;
  long run_generation_ = 0, last_eigen_generation_ = 0;
  int restarts_ = 0;
  // Boundary-penalty weights γ and whether they have been initialized.
  VecX gamma_;
  bool gamma_set_ = false;

  // --- per-generation workspace (capacity columns) ---
  MatX z_, y_, s_, x_;  // N(0,I) draws, B·D·z, unrepaired scaled samples, repaired user x
  VecX penalty2_;       // Σ γ (s − proj)² / ξ per candidate
  VecX lower_;                    // branch and bound: the candidates' lower bounds
  bool penalties_ready_ = false;  // branch and bound: step() computed penalty2_ already
  double generation_range_ = 0;   // f range of the generation for TolFun
  VecX fit_, raw_f_, scratch_;
  std::vector<int> order_;
  VecX y_w_, tmp_, tmp2_;
  MatX jacobi_a_, jacobi_v_, jacobi_tmp_;  // eigendecomposition workspace (n > kSmallDimension)
  // Up to kSmallDimension variables, Eigen's tridiagonal QR decomposes C: on matrices with that
  // compile-time maximum size its workspace is on the stack, so it does not allocate.
  static constexpr int kSmallDimension = 32;
  using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmallDimension,
                                 kSmallDimension>;
  Eigen::SelfAdjointEigenSolver<SmallMat> small_eigen_;
  long decompositions_ = 0;
  // Ring buffers: best f per generation (TolFun), IQR of f per generation (boundary weights),
  // best f so far per generation over all restarts (stagnation).
  VecX best_hist_, iqr_hist_, stall_hist_;
  int best_hist_len_ = 0, best_hist_pos_ = 0, iqr_hist_len_ = 0, iqr_hist_pos_ = 0;
  int stall_len_ = 0, stall_pos_ = 0;
  bool asked_ = false;

  Xoshiro256PlusPlus rng_;
  ZigguratNormal normal_;  // N(0, 1) for the samples
  CmaEsStop stop_ = CmaEsStop::kRunning;
  CmaEsResult result_;
};

// Adapts any callable double(const Ref<const VecX>&) to Objective, without allocating.
template <typename F>
class FunctionObjective final : public Objective {
 public:
  explicit FunctionObjective(F& f) : f_(f) {}
  double evaluate(const Eigen::Ref<const VecX>& x) override { return f_(x); }

 private:
  F& f_;
};

template <typename F>
requires std::is_invocable_r_v < double, F&, const Eigen::Ref<const VecX>
& > const CmaEsResult& CmaEs::minimize(F&& f, const Eigen::Ref<const VecX>& x0) {
  FunctionObjective<std::remove_reference_t<F>> objective(f);
  return minimize(static_cast<Objective&>(objective), x0);
}

template <typename F>
requires std::is_invocable_r_v < double, F&, const Eigen::Ref<const VecX>
& > const CmaEsResult& CmaEs::minimize(F&& f, const Eigen::Ref<const VecX>& x0,
                                       const Eigen::Ref<const MatX>& c0) {
  FunctionObjective<std::remove_reference_t<F>> objective(f);
  return minimize(static_cast<Objective&>(objective), x0, c0);
}

}  // namespace quadstep::optim
