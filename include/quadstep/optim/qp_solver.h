#pragma once
// Dense strictly convex QP solver: Goldfarb–Idnani dual active set (Math. Programming 27, 1983),
// extended to equalities and two-sided inequality rows, with warm start from the previous
// active set and a workspace sized once (no allocation per solve).
//
//   min ½ xᵀHx + gᵀx   s.t.   A x = b,   d_lo ≤ C x ≤ d_hi
//
// H must be symmetric positive definite (only its lower triangle is read for the Cholesky
// factor). Bounds may be ±infinity; rows with d_lo == d_hi are allowed.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "quadstep/core/types.h"

namespace quadstep::optim {

enum class QpStatus {
  kOptimal,
  kInfeasible,     // no x satisfies the constraints (or GI proved the dual unbounded)
  kMaxIterations,  // gave up; x is the last (dual feasible, primal infeasible) iterate
  kInvalidInput,   // NaN/Inf in the data, H not positive definite, sizes wrong or too big
};

const char* to_string(QpStatus status);

// One member of the active set: an equality row of A, or one side of an inequality row of C.
struct QpActiveConstraint {
  enum class Kind { kEquality, kLower, kUpper };
  Kind kind;
  int row;
};

class QpSolver {
 public:
  struct Options {
    // A row counts as violated when it misses its bound by more than
    // feasibility_tol · (‖c‖ + |bound|): scale-invariant under row scaling, and well above the
    // round-off of cᵀx for the condition numbers we expect (≤ 1e8).
    double feasibility_tol = 1e-9;
    // A new constraint is linearly dependent on the active ones when the part of L⁻¹n outside
    // their span is below dependence_tol · ‖L⁻¹n‖. Round-off there grows like eps·cond(L), and
    // cond(L) = √cond(H) ≈ 1e4 for cond(H) = 1e8, so 1e-10 leaves two digits of margin.
    double dependence_tol = 1e-10;
    // Cholesky pivots below pd_tol · max(diag H) mean "H is not positive definite".
    double pd_tol = 1e-14;
    // 0 selects 5 (n + m_eq + 2 m_in) + 20; GI takes about one step per active constraint plus
    // one per drop, so this only stops pathological cycling.
    int max_iterations = 0;
    // Start from the previous solution's active set (the WBC solves nearly the same QP every
    // tick). Always correct: stale constraints are dropped by their multipliers' signs.
    bool warm_start = true;
  };

  QpSolver(int n_max, int eq_max, int ineq_max);
  QpSolver(int n_max, int eq_max, int ineq_max, const Options& options);

  // Solves the QP. A may have 0 rows (b then has 0 entries), C likewise. Allocates nothing.
  QpStatus solve(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g,
                 const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b,
                 const Eigen::Ref<const MatX>& C, const Eigen::Ref<const VecX>& d_lo,
                 const Eigen::Ref<const VecX>& d_hi);

  // Forgets the remembered active set: the next solve starts cold.
  void reset_warm_start();

  const Options& options() const { return options_; }
  void set_options(const Options& options) { options_ = options; }

  // Results of the last solve().
  QpStatus status() const { return status_; }
  auto x() const { return x_.head(n_); }
  double objective() const { return objective_; }
  int iterations() const { return iterations_; }
  std::span<const QpActiveConstraint> active_set() const {
    return {active_.data(), static_cast<size_t>(q_)};
  }
  // Multipliers with H x + g = Aᵀ y + Cᵀ z: z_i ≥ 0 at a lower bound, ≤ 0 at an upper bound,
  // 0 for an inactive row. Valid when status() == kOptimal.
  auto eq_multipliers() const { return y_.head(m_eq_); }
  auto ineq_multipliers() const { return z_.head(m_in_); }

  int n_max() const { return n_max_; }
  int eq_max() const { return eq_max_; }
  int ineq_max() const { return ineq_max_; }

 private:
  // Row k of the stacked constraint set [A; C] written as nᵀx ≥ bound (equalities use n = a_i).
  auto normal(int row) const { return nt_.col(row).head(n_); }
  double row_norm(int row) const { return row_norm_[row]; }

  bool load(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g,
            const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b,
            const Eigen::Ref<const MatX>& C, const Eigen::Ref<const VecX>& d_lo,
            const Eigen::Ref<const VecX>& d_hi);
  bool factor_hessian(const Eigen::Ref<const MatX>& H);
  QpStatus run(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g);
  bool add_forced(int row, QpActiveConstraint::Kind kind);
  void solve_on_active_set();
  void compute_steps(double sign, int row);
  bool add_to_active_set(double sign, int row, QpActiveConstraint::Kind kind, double u);
  void drop_from_active_set(int k);
  bool violates(int row, double value, double bound) const;
  void finish(QpStatus status, const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g);

  Options options_;
  int n_max_, eq_max_, ineq_max_;

  // Problem copied into solver-friendly layout: constraint normals as contiguous columns.
  int n_ = 0, m_eq_ = 0, m_in_ = 0;
  MatX nt_;       // n_max × (eq_max + ineq_max): [Aᵀ Cᵀ]
  VecX lo_, hi_;  // stacked bounds; equalities have lo = hi = b
  VecX row_norm_;

  // Factorization: L Lᵀ = H, J = L⁻ᵀ Q, R upper triangular with L⁻¹ N_active = Q [R; 0].
  MatX l_, j_, r_;
  int q_ = 0;
  std::vector<QpActiveConstraint> active_;  // size n_max, first q_ used
  VecX u_;                                  // multipliers of the active set (sign-adjusted)
  VecX active_bound_;                       // bound of each active row in nᵀx ≥ bound form
  std::vector<signed char> side_;           // per stacked row: +1 lower / -1 upper active, 0 not
  std::vector<char> dependent_eq_;          // equality skipped as linearly dependent

  // Work vectors.
  VecX x_, x0_, d_, z_step_, r_step_, w_, tmp_, slack_;

  // Warm start memory: the previous optimal active inequality rows.
  std::vector<QpActiveConstraint> warm_;
  int num_warm_ = 0;

  // Results.
  QpStatus status_ = QpStatus::kInvalidInput;
  double objective_ = 0.0;
  int iterations_ = 0;
  VecX y_, z_;
};

}  // namespace quadstep::optim
