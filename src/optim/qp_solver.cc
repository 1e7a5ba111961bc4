#include "quadstep/optim/qp_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadstep::optim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Plane rotation with [c s; -s c] [a; b] = [h; 0]. Plain sqrt instead of std::hypot: hypot's
// overflow guard costs ~10x, and the entries here are far from overflow.
struct Givens {
  double c, s, h;
};
inline Givens make_givens(double a, double b) {
  if (b == 0.0) return {1.0, 0.0, a};
  const double h = std::sqrt(a * a + b * b);
  return {a / h, b / h, h};
}

// J ← J Gᵀ on two columns, keeping L⁻¹N = Q[R; 0] consistent after rotating rows of [R; 0].
inline void rotate_columns(double* __restrict ci, double* __restrict cj, int n, const Givens& g) {
  for (int k = 0; k < n; ++k) {
    const double a = ci[k], b = cj[k];
    ci[k] = g.c * a + g.s * b;
    cj[k] = -g.s * a + g.c * b;
  }
}

// Eigen's allFinite() is a non-vectorized x − x == x − x reduction, ~10% of a warm solve;
// v − v == 0 per entry is false exactly for NaN and ±inf.
template <typename Derived>
bool all_finite(const Eigen::DenseBase<Derived>& m) {
  bool ok = true;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double v = m(i, j);
      ok &= (v - v == 0.0);
    }
  }
  return ok;
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

QpSolver::QpSolver(int n_max, int eq_max, int ineq_max)
    : QpSolver(n_max, eq_max, ineq_max, Options{}) {}

QpSolver::QpSolver(int n_max, int eq_max, int ineq_max, const Options& options)
    : options_(options), n_max_(n_max), eq_max_(eq_max), ineq_max_(ineq_max) {
  if (n_max < 1 || eq_max < 0 || ineq_max < 0) {
    throw std::invalid_argument("QpSolver: sizes must be n_max >= 1, eq_max >= 0, ineq_max >= 0");
  }
  // Everything a solve touches is sized here, for the largest problem.
  const int m_max = eq_max + ineq_max;
  nt_ = MatX::Zero(n_max, std::max(m_max, 1));
  lo_ = VecX::Zero(m_max);
  hi_ = VecX::Zero(m_max);
  row_norm_ = VecX::Zero(m_max);
  l_ = MatX::Zero(n_max, n_max);
  j_ = MatX::Zero(n_max, n_max);
  r_ = MatX::Zero(n_max, n_max);
  active_.resize(n_max);
  u_ = VecX::Zero(n_max);
  active_bound_ = VecX::Zero(n_max);
  side_.assign(m_max, 0);
  dependent_eq_.assign(eq_max, 0);
  x_ = VecX::Zero(n_max);
  x0_ = VecX::Zero(n_max);
  d_ = VecX::Zero(n_max);
  z_step_ = VecX::Zero(n_max);
  r_step_ = VecX::Zero(n_max);
  w_ = VecX::Zero(n_max);
  tmp_ = VecX::Zero(n_max);
  slack_ = VecX::Zero(std::max(m_max, 1));
  warm_.resize(n_max);
  y_ = VecX::Zero(eq_max);
  z_ = VecX::Zero(ineq_max);
}

void QpSolver::reset_warm_start() { num_warm_ = 0; }

QpStatus QpSolver::solve(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g,
                         const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b,
                         const Eigen::Ref<const MatX>& C, const Eigen::Ref<const VecX>& d_lo,
                         const Eigen::Ref<const VecX>& d_hi) {
  iterations_ = 0;
  q_ = 0;
  if (!load(H, g, A, b, C, d_lo, d_hi)) {
    n_ = m_eq_ = m_in_ = 0;
    objective_ = std::numeric_limits<double>::quiet_NaN();
    status_ = QpStatus::kInvalidInput;
    num_warm_ = 0;
    return status_;
  }
  finish(run(H, g), H, g);
  return status_;
}

bool QpSolver::load(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g,
                    const Eigen::Ref<const MatX>& A, const Eigen::Ref<const VecX>& b,
                    const Eigen::Ref<const MatX>& C, const Eigen::Ref<const VecX>& d_lo,
                    const Eigen::Ref<const VecX>& d_hi) {
  // Sizes: a matrix without rows may have any number of columns.
  const int n = static_cast<int>(H.rows());
  const int m_eq = static_cast<int>(A.rows());
  const int m_in = static_cast<int>(C.rows());
  if (n < 1 || n > n_max_ || H.cols() != n || g.size() != n) return false;
  if (m_eq > eq_max_ || (m_eq > 0 && A.cols() != n) || b.size() != m_eq) return false;
  if (m_in > ineq_max_ || (m_in > 0 && C.cols() != n)) return false;
  if (d_lo.size() != m_in || d_hi.size() != m_in) return false;

  // Matrices and b must be finite; bounds may be ±inf but not NaN.
  if (!all_finite(H) || !all_finite(g) || !all_finite(b)) return false;
  if (m_eq > 0 && !all_finite(A)) return false;
  if (m_in > 0 && !all_finite(C)) return false;
  if (d_lo.hasNaN() || d_hi.hasNaN()) return false;

  n_ = n;
  m_eq_ = m_eq;
  m_in_ = m_in;
  // Normals as contiguous columns: the hot loops take dot products with them.
  if (m_eq > 0) nt_.topLeftCorner(n, m_eq) = A.transpose();
  if (m_in > 0) nt_.block(0, m_eq, n, m_in) = C.transpose();
  lo_.head(m_eq) = b;
  hi_.head(m_eq) = b;
  lo_.segment(m_eq, m_in) = d_lo;
  hi_.segment(m_eq, m_in) = d_hi;
  for (int k = 0; k < m_eq + m_in; ++k) {
    row_norm_[k] = normal(k).norm();
    side_[k] = 0;
  }
  return true;
}

bool QpSolver::factor_hessian(const Eigen::Ref<const MatX>& H) {
  const int n = n_;
  const int ld = n_max_;
  double* L = l_.data();
  double max_diag = 0.0;
  for (int j = 0; j < n; ++j) {
    max_diag = std::max(max_diag, H(j, j));
    for (int i = j; i < n; ++i) L[i + j * ld] = H(i, j);
  }
  if (!(max_diag > 0.0)) return false;

  // Left-looking Cholesky by column axpys (contiguous in column-major storage).
  for (int j = 0; j < n; ++j) {
    double* __restrict lj = L + j * ld;
    for (int k = 0; k < j; ++k) {
      const double* __restrict lk = L + k * ld;
      const double ljk = lk[j];
      for (int i = j; i < n; ++i) lj[i] -= lk[i] * ljk;
    }
    if (!(lj[j] > options_.pd_tol * max_diag)) return false;
    const double ljj = std::sqrt(lj[j]);
    lj[j] = ljj;
    const double inv = 1.0 / ljj;
    for (int i = j + 1; i < n; ++i) lj[i] *= inv;
  }

  // J = L⁻ᵀ: row c of J is column c of L⁻¹, found by forward substitution on e_c.
  double* J = j_.data();
  double* __restrict v = tmp_.data();
  for (int c = 0; c < n; ++c) {
    std::fill(v, v + n, 0.0);
    v[c] = 1.0;
    for (int k = c; k < n; ++k) {
      const double* __restrict lk = L + k * ld;
      v[k] /= lk[k];
      const double vk = v[k];
      for (int i = k + 1; i < n; ++i) v[i] -= lk[i] * vk;
    }
    for (int i = 0; i < c; ++i) J[c + i * ld] = 0.0;
    for (int i = c; i < n; ++i) J[c + i * ld] = v[i];
  }
  return true;
}

bool QpSolver::violates(int row, double value, double bound) const {
  return value > options_.feasibility_tol * (row_norm_[row] + std::abs(bound));
}

void QpSolver::compute_steps(double sign, int row) {
  const int n = n_, q = q_;
  auto J = j_.topLeftCorner(n, n);
  // d = Jᵀ n⁺: its first q entries give the dual step, the rest the primal one.
  d_.head(n).noalias() = J.transpose() * normal(row);
  if (sign < 0) d_.head(n) = -d_.head(n);
  if (q < n) {
    z_step_.head(n).noalias() = J.rightCols(n - q) * d_.segment(q, n - q);
  } else {
    z_step_.head(n).setZero();
  }
  if (q > 0) {
    r_step_.head(q) = d_.head(q);
    r_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_step_.head(q));
  }
}

bool QpSolver::add_to_active_set(double sign, int row, QpActiveConstraint::Kind kind, double u) {
  const int n = n_, q = q_;
  if (q >= n) return false;
  // Rotate d[q+1..n) into d[q], bottom up, carrying the rotations into J.
  double* d = d_.data();
  double* J = j_.data();
  const int ld = n_max_;
  for (int j = n - 1; j > q; --j) {
    if (d[j] == 0.0) continue;
    const Givens gr = make_givens(d[j - 1], d[j]);
    d[j - 1] = gr.h;
    d[j] = 0.0;
    rotate_columns(J + (j - 1) * ld, J + j * ld, n, gr);
  }
  if (d[q] == 0.0) return false;
  r_.col(q).head(q + 1) = d_.head(q + 1);
  active_[q] = {kind, row};
  u_[q] = u;
  active_bound_[q] = sign > 0 ? lo_[row] : -hi_[row];
  side_[row] = sign > 0 ? 1 : -1;
  ++q_;
  return true;
}

void QpSolver::drop_from_active_set(int k) {
  const int n = n_, q = q_;
  side_[active_[k].row] = 0;
  // Remove column k of R and the entry's bookkeeping; R becomes upper Hessenberg from k on.
  for (int j = k; j < q - 1; ++j) {
    r_.col(j).head(j + 2) = r_.col(j + 1).head(j + 2);
    active_[j] = active_[j + 1];
    u_[j] = u_[j + 1];
    active_bound_[j] = active_bound_[j + 1];
  }
  // Restore triangularity with rotations of rows (j, j+1), carried into J's columns.
  double* J = j_.data();
  const int ld = n_max_;
  for (int j = k; j < q - 1; ++j) {
    const Givens gr = make_givens(r_(j, j), r_(j + 1, j));
    r_(j, j) = gr.h;
    r_(j + 1, j) = 0.0;
    for (int c = j + 1; c < q - 1; ++c) {
      const double a = r_(j, c), b = r_(j + 1, c);
      r_(j, c) = gr.c * a + gr.s * b;
      r_(j + 1, c) = -gr.s * a + gr.c * b;
    }
    rotate_columns(J + j * ld, J + (j + 1) * ld, n, gr);
  }
  --q_;
}

bool QpSolver::add_forced(int row, QpActiveConstraint::Kind kind) {
  const double sign = kind == QpActiveConstraint::Kind::kUpper ? -1.0 : 1.0;
  const int n = n_, q = q_;
  // Only d = Jᵀn⁺ is needed: x and u are solved for once the start set is complete.
  d_.head(n).noalias() = j_.topLeftCorner(n, n).transpose() * normal(row);
  if (sign < 0) d_.head(n) = -d_.head(n);
  const double d_norm = d_.head(n).norm();
  const double d2_norm = q < n ? d_.segment(q, n - q).norm() : 0.0;
  if (!(d2_norm > options_.dependence_tol * d_norm)) return false;
  return add_to_active_set(sign, row, kind, 0.0);
}

void QpSolver::solve_on_active_set() {
  // Minimizer of the objective with the active rows as equalities:
  //   w = R⁻ᵀ (b_A − N_Aᵀ x₀),  x = x₀ + J₁ w,  u = R⁻¹ w.
  const int n = n_, q = q_;
  for (int k = 0; k < q; ++k) {
    const double sign = active_[k].kind == QpActiveConstraint::Kind::kUpper ? -1.0 : 1.0;
    w_[k] = active_bound_[k] - sign * normal(active_[k].row).dot(x0_.head(n));
  }
  auto R = r_.topLeftCorner(q, q);
  R.transpose().triangularView<Eigen::Lower>().solveInPlace(w_.head(q));
  x_.head(n) = x0_.head(n);
  x_.head(n).noalias() += j_.topLeftCorner(n, q) * w_.head(q);
  u_.head(q) = w_.head(q);
  R.triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
}

QpStatus QpSolver::run(const Eigen::Ref<const MatX>& H, const Eigen::Ref<const VecX>& g) {
  using Kind = QpActiveConstraint::Kind;
  const int n = n_, m_eq = m_eq_, m_in = m_in_;
  if (!factor_hessian(H)) return QpStatus::kInvalidInput;
  for (int i = 0; i < m_eq; ++i) dependent_eq_[i] = 0;

  // Bounds that no x can meet.
  for (int k = m_eq; k < m_eq + m_in; ++k) {
    if (lo_[k] > hi_[k] || lo_[k] == kInf || hi_[k] == -kInf) return QpStatus::kInfeasible;
  }

  // Unconstrained minimizer x₀ = −H⁻¹g = −J Jᵀ g.
  auto J = j_.topLeftCorner(n, n);
  tmp_.head(n).noalias() = J.transpose() * g;
  x0_.head(n).noalias() = -J * tmp_.head(n);
  x_.head(n) = x0_.head(n);

  // Start pair: equalities, then (warm start) the previous active inequalities, all taken as
  // equalities; linearly dependent rows are skipped.
  for (int i = 0; i < m_eq; ++i) {
    if (!add_forced(i, Kind::kEquality)) dependent_eq_[i] = 1;
  }
  if (options_.warm_start) {
    for (int k = 0; k < num_warm_ && q_ < n; ++k) {
      const QpActiveConstraint& w = warm_[k];
      if (w.row >= m_in) continue;
      const int row = m_eq + w.row;
      const double bound = w.kind == Kind::kLower ? lo_[row] : hi_[row];
      if (!std::isfinite(bound) || side_[row] != 0) continue;
      add_forced(row, w.kind);
    }
  }
  if (q_ > 0) {
    solve_on_active_set();
    // GI needs u ≥ 0 on the starting inequalities: drop the most negative until none is left.
    for (;;) {
      int worst = -1;
      double worst_u = 0.0;
      for (int k = 0; k < q_; ++k) {
        if (active_[k].kind != Kind::kEquality && u_[k] < worst_u) {
          worst_u = u_[k];
          worst = k;
        }
      }
      if (worst < 0) break;
      drop_from_active_set(worst);
      ++iterations_;
      solve_on_active_set();
    }
  }

  // A dependent equality holds wherever the independent ones do, or never.
  for (int i = 0; i < m_eq; ++i) {
    if (dependent_eq_[i] && violates(i, std::abs(normal(i).dot(x_.head(n)) - lo_[i]), lo_[i])) {
      return QpStatus::kInfeasible;
    }
  }

  const int max_iterations =
      options_.max_iterations > 0 ? options_.max_iterations : 5 * (n + m_eq + 2 * m_in) + 20;
  for (;;) {
    // Most violated inactive side, measured as distance (violation / ‖c‖).
    if (m_in > 0) {
      slack_.head(m_in).noalias() = nt_.block(0, m_eq, n, m_in).transpose() * x_.head(n);
    }
    int p = -1;
    double sign = 0.0, worst = 0.0;
    for (int j = 0; j < m_in; ++j) {
      const int row = m_eq + j;
      if (side_[row] != 0) continue;
      const double v = slack_[j];
      const double scale = 1.0 / std::max(row_norm_[row], 1e-300);
      if (lo_[row] > -kInf && violates(row, lo_[row] - v, lo_[row]) &&
          (lo_[row] - v) * scale > worst) {
        worst = (lo_[row] - v) * scale;
        p = row;
        sign = 1.0;
      }
      if (hi_[row] < kInf && violates(row, v - hi_[row], hi_[row]) &&
          (v - hi_[row]) * scale > worst) {
        worst = (v - hi_[row]) * scale;
        p = row;
        sign = -1.0;
      }
    }
    if (p < 0) return QpStatus::kOptimal;

    // Goldfarb–Idnani step for p: partial steps drop blocking constraints until p enters.
    const Kind kind = sign > 0 ? Kind::kLower : Kind::kUpper;
    const double bound = sign > 0 ? lo_[p] : -hi_[p];
    double u_p = 0.0;
    for (;;) {
      if (++iterations_ > max_iterations) return QpStatus::kMaxIterations;
      compute_steps(sign, p);
      const int q = q_;
      const double d_norm = d_.head(n).norm();
      const double d2_norm = q < n ? d_.segment(q, n - q).norm() : 0.0;
      const bool dependent = !(d2_norm > options_.dependence_tol * d_norm);

      // Dual step length: the first active inequality whose multiplier reaches zero.
      double t1 = kInf;
      int k_drop = -1;
      for (int k = 0; k < q; ++k) {
        if (active_[k].kind != Kind::kEquality && r_step_[k] > 0.0) {
          const double t = u_[k] / r_step_[k];
          if (t < t1) {
            t1 = t;
            k_drop = k;
          }
        }
      }
      // Primal step length: the one that makes p active (zᵀn⁺ = ‖d₂‖²).
      double t2 = kInf;
      if (!dependent) {
        const double s = sign * normal(p).dot(x_.head(n)) - bound;
        t2 = std::max(0.0, -s / (d2_norm * d2_norm));
      }
      const double t = std::min(t1, t2);
      if (t == kInf) return QpStatus::kInfeasible;

      if (t2 < kInf) x_.head(n) += t * z_step_.head(n);
      u_.head(q) -= t * r_step_.head(q);
      u_p += t;
      if (t2 <= t1) {
        if (!add_to_active_set(sign, p, kind, u_p)) return QpStatus::kInfeasible;
        break;
      }
      drop_from_active_set(k_drop);
    }
  }
}

void QpSolver::finish(QpStatus status, const Eigen::Ref<const MatX>& H,
                      const Eigen::Ref<const VecX>& g) {
  using Kind = QpActiveConstraint::Kind;
  status_ = status;
  const int n = n_;
  if (status == QpStatus::kInvalidInput) {
    q_ = 0;
    x_.head(n).setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  tmp_.head(n).noalias() = H * x_.head(n);
  objective_ = 0.5 * x_.head(n).dot(tmp_.head(n)) + g.dot(x_.head(n));

  // Multipliers back in the caller's sign convention.
  y_.head(m_eq_).setZero();
  z_.head(m_in_).setZero();
  for (int k = 0; k < q_; ++k) {
    const QpActiveConstraint& a = active_[k];
    if (a.kind == Kind::kEquality) {
      y_[a.row] = u_[k];
    } else {
      z_[a.row - m_eq_] = a.kind == Kind::kLower ? u_[k] : -u_[k];
    }
  }
  // Report inequality rows in C's numbering.
  for (int k = 0; k < q_; ++k) {
    if (active_[k].kind != Kind::kEquality) active_[k].row -= m_eq_;
  }

  // Remember the active inequalities only from a solution worth starting from.
  num_warm_ = 0;
  if (status == QpStatus::kOptimal) {
    for (int k = 0; k < q_; ++k) {
      if (active_[k].kind != Kind::kEquality) warm_[num_warm_++] = active_[k];
    }
  }
}

}  // namespace quadstep::optim
