#include "quadstep/optim/cma_es.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace quadstep::optim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

int default_lambda(int n) { return 4 + static_cast<int>(std::floor(3.0 * std::log(n))); }

// TolFun history length (Hansen's tutorial, B.3): 10 + ⌈30n/λ⌉ generations.
int tolfun_history(int n, int lambda) {
  return 10 + static_cast<int>(std::ceil(30.0 * n / lambda));
}

// Boundary-penalty IQR history length (Hansen et al. 2009): 20 + 3n/λ generations.
int iqr_history(int n, int lambda) { return 20 + static_cast<int>(std::ceil(3.0 * n / lambda)); }

int grown_lambda(int lambda, double factor) {
  return std::max(lambda + 1, static_cast<int>(std::lround(lambda * factor)));
}

// Cyclic Jacobi eigendecomposition of the symmetric a (destroyed: ends diagonal), v ← the
// eigenvectors as columns. Allocation-free, which Eigen's SelfAdjointEigenSolver is not on
// matrices without a compile-time maximum size (used above CmaEs::kSmallDimension variables).
void jacobi_eigen(MatX& a, MatX& v) {
  const int n = static_cast<int>(a.rows());
  v.setIdentity();
  for (int sweep = 0; sweep < 50; ++sweep) {
    // An off-diagonal entry at rounding level against its diagonal pair counts as zero (for a
    // positive-definite C, |a_pq| <= sqrt(a_pp·a_qq)); a sweep without rotation ends the loop.
    int rotations = 0;
    for (int p = 0; p < n - 1; ++p) {
      for (int q = p + 1; q < n; ++q) {
        const double apq = a(p, q);
        if (std::abs(apq) <= 1e-15 * std::sqrt(std::abs(a(p, p) * a(q, q)))) {
          a(p, q) = a(q, p) = 0.0;
          continue;
        }
        ++rotations;
        // Rotation angle that zeroes a(p, q): t = tan φ, the smaller root of t² + 2θt − 1 = 0.
        const double app = a(p, p), aqq = a(q, q);
        const double theta = (aqq - app) / (2.0 * apq);
        const double t =
            std::abs(theta) > 1e150
                ? 0.5 / theta
                : (theta >= 0.0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0);
        const double s = t * c;
        // A ← Jᵀ A J (J the (p, q) rotation): columns p, q rotate, rows mirror them by
        // symmetry, and the 2×2 block becomes diag(a_pp − t·a_pq, a_qq + t·a_pq).
        for (int k = 0; k < n; ++k) {
          if (k == p || k == q) continue;
          const double akp = a(k, p), akq = a(k, q);
          a(k, p) = a(p, k) = c * akp - s * akq;
          a(k, q) = a(q, k) = s * akp + c * akq;
        }
        a(p, p) = app - t * apq;
        a(q, q) = aqq + t * apq;
        a(p, q) = a(q, p) = 0.0;
        // V ← V J.
        for (int k = 0; k < n; ++k) {
          const double vkp = v(k, p), vkq = v(k, q);
          v(k, p) = c * vkp - s * vkq;
          v(k, q) = s * vkp + c * vkq;
        }
      }
    }
    if (rotations == 0) return;
  }
}

}  // namespace

const char* to_string(CmaEsStop reason) {
  switch (reason) {
    case CmaEsStop::kRunning:
      return "running";
    case CmaEsStop::kMaxEvaluations:
      return "max_evaluations";
    case CmaEsStop::kMaxGenerations:
      return "max_generations";
    case CmaEsStop::kTargetReached:
      return "target_reached";
    case CmaEsStop::kFTolerance:
      return "f_tolerance";
    case CmaEsStop::kSigmaTolerance:
      return "sigma_tolerance";
    case CmaEsStop::kConditionLimit:
      return "condition_limit";
    case CmaEsStop::kStagnation:
      return "stagnation";
  }
  return "unknown";
}

CmaEs::CmaEs(int dimension, const CmaEsOptions& options) : n_(dimension), opt_(options) {
  if (n_ < 1) throw std::invalid_argument("CmaEs: dimension must be >= 1");
  if (!(opt_.sigma0 > 0.0)) throw std::invalid_argument("CmaEs: sigma0 must be > 0");
  if (!(opt_.parent_fraction > 0.0 && opt_.parent_fraction <= 1.0)) {
    throw std::invalid_argument("CmaEs: parent_fraction must be in (0, 1]");
  }
  if (opt_.max_restarts < 0) throw std::invalid_argument("CmaEs: max_restarts must be >= 0");
  if (!(opt_.restart_lambda_factor >= 1.0)) {
    throw std::invalid_argument("CmaEs: restart_lambda_factor must be >= 1");
  }
  if (opt_.lower.size() != opt_.upper.size() ||
      (opt_.lower.size() != 0 && opt_.lower.size() != n_)) {
    throw std::invalid_argument("CmaEs: lower/upper must both be empty or of size " +
                                std::to_string(n_));
  }
  bounded_ = opt_.lower.size() == n_;
  if (bounded_ && !(opt_.lower.array() < opt_.upper.array()).all()) {
    throw std::invalid_argument("CmaEs: lower < upper required in every coordinate");
  }

  // The scaled space: the box maps to [0, 10] (linScalingStrategy), else the given scaling.
  offset_ = VecX::Zero(n_);
  scale_ = VecX::Ones(n_);
  if (bounded_ && opt_.scale_to_bounds) {
    if (!opt_.lower.allFinite() || !opt_.upper.allFinite()) {
      throw std::invalid_argument("CmaEs: scale_to_bounds needs finite bounds");
    }
    offset_ = opt_.lower;
    scale_ = (opt_.upper - opt_.lower) / kScaledRange;
  } else if (opt_.scaling.size() != 0) {
    if (opt_.scaling.size() != n_ || !(opt_.scaling.array() > 0.0).all()) {
      throw std::invalid_argument("CmaEs: scaling must have size n and be positive");
    }
    scale_ = opt_.scaling;
  }
  lo_ = VecX::Constant(n_, -kInf);
  hi_ = VecX::Constant(n_, kInf);
  if (bounded_) {
    for (int i = 0; i < n_; ++i) {
      lo_(i) = to_scaled(i, opt_.lower(i));
      hi_(i) = to_scaled(i, opt_.upper(i));
    }
  }

  lambda0_ = opt_.lambda > 0 ? opt_.lambda : default_lambda(n_);
  if (lambda0_ < 2) throw std::invalid_argument("CmaEs: lambda must be >= 2");
  history_capacity_ = std::max(tolfun_history(n_, lambda0_), iqr_history(n_, lambda0_));
  int capacity = lambda0_;
  if (opt_.preallocate_restarts) {
    for (int r = 0; r < opt_.max_restarts; ++r) {
      capacity = grown_lambda(capacity, opt_.restart_lambda_factor);
    }
  }

  // Everything the generation loop touches is sized here, once.
  c_ = MatX::Identity(n_, n_);
  b_ = MatX::Identity(n_, n_);
  jacobi_a_ = MatX::Zero(n_, n_);
  jacobi_v_ = MatX::Zero(n_, n_);
  jacobi_tmp_ = MatX::Zero(n_, n_);
  // (small_eigen_ stays default-constructed: its storage has the fixed maximum size, and Eigen's
  // sized constructor leaves its status uninitialized, which UBSan reports once it is copied.)
  d_ = VecX::Ones(n_);
  m_ = VecX::Zero(n_);
  start_mean_ = VecX::Zero(n_);
  p_sigma_ = VecX::Zero(n_);
  p_c_ = VecX::Zero(n_);
  y_w_ = VecX::Zero(n_);
  tmp_ = VecX::Zero(n_);
  tmp2_ = VecX::Zero(n_);
  gamma_ = VecX::Zero(n_);
  best_hist_ = VecX::Zero(history_capacity_);
  iqr_hist_ = VecX::Zero(history_capacity_);
  stall_hist_ = VecX::Zero(std::max(1L, opt_.stagnation_generations + 1));
  result_.best_x = VecX::Zero(n_);
  rng_.seed(opt_.seed);
  reserve(capacity);
  configure(lambda0_);
  reset_run(start_mean_);
}

void CmaEs::reserve(int lambda_capacity) {
  if (lambda_capacity <= capacity_) return;
  capacity_ = lambda_capacity;
  z_.resize(n_, capacity_);
  y_.resize(n_, capacity_);
  s_.resize(n_, capacity_);
  x_.resize(n_, capacity_);
  penalty2_.resize(capacity_);
  lower_.resize(capacity_);
  fit_.resize(capacity_);
  raw_f_.resize(capacity_);
  scratch_.resize(std::max(capacity_, history_capacity_));
  order_.resize(capacity_);
  weights_.resize(capacity_);
}

void CmaEs::configure(int lambda) {
  // Default strategy parameters (Hansen's tutorial, Table 1), positive weights only: the
  // tutorial's w'_i = ln((λ+1)/2) − ln i over the μ best (μ = λ/2 unless parent_fraction says
  // otherwise), normalized.
  lambda_ = lambda;
  mu_ = std::max(1, static_cast<int>(std::floor(lambda_ * opt_.parent_fraction)));
  double sum = 0.0;
  for (int i = 0; i < mu_; ++i) {
    weights_(i) = std::log((lambda_ + 1) / 2.0) - std::log(i + 1.0);
    sum += weights_(i);
  }
  double sum2 = 0.0;
  for (int i = 0; i < mu_; ++i) {
    weights_(i) /= sum;
    sum2 += weights_(i) * weights_(i);
  }
  const double n = n_;
  mu_eff_ = 1.0 / sum2;
  c_sigma_ = (mu_eff_ + 2.0) / (n + mu_eff_ + 5.0);
  d_sigma_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff_ - 1.0) / (n + 1.0)) - 1.0) + c_sigma_;
  c_c_ = (4.0 + mu_eff_ / n) / (n + 4.0 + 2.0 * mu_eff_ / n);
  c_1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff_);
  c_mu_ = std::min(1.0 - c_1_,
                   2.0 * (mu_eff_ - 2.0 + 1.0 / mu_eff_) / ((n + 2.0) * (n + 2.0) + mu_eff_));
  chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  // Lazy eigendecomposition: every 1/((c1 + cμ)·n·10) generations (tutorial, B.2), so its
  // O(n³) cost amortizes to O(n²) per sample.
  eigen_gap_ = std::max(1L, static_cast<long>(std::floor(1.0 / ((c_1_ + c_mu_) * n * 10.0))));
  eigen_gap_ = std::max(eigen_gap_, opt_.min_eigen_gap);
}

void CmaEs::reset_run(const Eigen::Ref<const VecX>& mean_scaled) {
  m_ = mean_scaled;
  sigma_ = opt_.sigma0;
  c_.setIdentity();
  b_.setIdentity();
  d_.setOnes();
  p_sigma_.setZero();
  p_c_.setZero();
  gamma_.setZero();
  gamma_set_ = false;
  run_generation_ = 0;
  last_eigen_generation_ = 0;
  decompositions_ = 0;
  best_hist_len_ = best_hist_pos_ = iqr_hist_len_ = iqr_hist_pos_ = 0;
  asked_ = false;
  stop_ = CmaEsStop::kRunning;
}

void CmaEs::start(const Eigen::Ref<const VecX>& x0) {
  if (x0.size() != n_) throw std::invalid_argument("CmaEs::start: x0 has the wrong size");
  restarts_ = 0;
  if (lambda_ != lambda0_) configure(lambda0_);
  for (int i = 0; i < n_; ++i) start_mean_(i) = std::clamp(to_scaled(i, x0(i)), lo_(i), hi_(i));
  result_.best_f = kInf;
  result_.best_x = offset_ + scale_.cwiseProduct(start_mean_);
  result_.evaluations = 0;
  result_.generations = 0;
  result_.restarts = 0;
  result_.final_lambda = lambda_;
  result_.final_sigma = opt_.sigma0;
  result_.reason = CmaEsStop::kRunning;
  stall_len_ = stall_pos_ = 0;
  reset_run(start_mean_);
}

void CmaEs::start(const Eigen::Ref<const VecX>& x0, const Eigen::Ref<const MatX>& c0) {
  if (c0.rows() != n_ || c0.cols() != n_)
    throw std::invalid_argument("CmaEs::start: c0 has the wrong size");
  start(x0);
  c_ = c0;
  update_eigensystem();
}

Eigen::Ref<const MatX> CmaEs::ask() {
  // x_k = m + σ·B·D·z_k, z_k ~ N(0, I) (tutorial, eq. 38–40); the objective sees proj(x_k).
  // The λ columns of B·D·Z as one matrix product (the blocking workspace is on the stack); s_
  // holds D·Z until it is overwritten with the samples below.
  // (The generator's state in a local, so it stays in registers between the draws.)
  Xoshiro256PlusPlus rng = rng_;
  for (int k = 0; k < lambda_; ++k)
    for (int i = 0; i < n_; ++i) z_(i, k) = normal_(rng);
  rng_ = rng;
  s_.leftCols(lambda_).noalias() = d_.asDiagonal() * z_.leftCols(lambda_);
  y_.leftCols(lambda_).noalias() = b_ * s_.leftCols(lambda_);
  for (int k = 0; k < lambda_; ++k) {
    for (int i = 0; i < n_; ++i) {
      s_(i, k) = m_(i) + sigma_ * y_(i, k);
      x_(i, k) = offset_(i) + scale_(i) * std::clamp(s_(i, k), lo_(i), hi_(i));
    }
  }
  asked_ = true;
  return x_.leftCols(lambda_);
}

void CmaEs::record_fitness_scale(double scale) {
  const int len = iqr_history(n_, lambda_);
  iqr_hist_(iqr_hist_pos_) = scale;
  iqr_hist_pos_ = (iqr_hist_pos_ + 1) % std::min(len, history_capacity_);
  iqr_hist_len_ = std::min(iqr_hist_len_ + 1, std::min(len, history_capacity_));
}

void CmaEs::update_boundary_weights() {
  // Δfit: the median of the recent generations' fitness scales (IQR of f).
  double dfit = 0.0;
  if (iqr_hist_len_ > 0) {
    for (int h = 0; h < iqr_hist_len_; ++h) scratch_(h) = iqr_hist_(h);
    std::nth_element(scratch_.data(), scratch_.data() + iqr_hist_len_ / 2,
                     scratch_.data() + iqr_hist_len_);
    dfit = scratch_(iqr_hist_len_ / 2);
  }
  dfit = std::max(dfit, 1e-300);

  double mean_diag = 0.0;
  for (int i = 0; i < n_; ++i) mean_diag += c_(i, i);
  mean_diag /= n_;
  const double gamma0 = 2.0 * dfit / (sigma_ * sigma_ * mean_diag);
  // Set the weights in the first generation; raise them to the current scale whenever the mean
  // is infeasible, and grow them in coordinates where it is clearly infeasible.
  if (!gamma_set_) {
    gamma_.setConstant(gamma0);
    gamma_set_ = true;
  } else if (mean_outside()) {
    const double grow = std::pow(1.1, std::max(1.0, mu_eff_ / (10.0 * n_)));
    const double tol = 3.0 * std::max(1.0, std::sqrt(static_cast<double>(n_)) / mu_eff_);
    for (int i = 0; i < n_; ++i) {
      gamma_(i) = std::max(gamma_(i), gamma0);
      const double dist = std::abs(m_(i) - std::clamp(m_(i), lo_(i), hi_(i)));
      if (dist > tol * sigma_ * std::sqrt(c_(i, i))) gamma_(i) *= grow;
    }
  }
}

void CmaEs::compute_penalties() {
  double mean_log = 0.0;
  for (int i = 0; i < n_; ++i) mean_log += std::log(c_(i, i));
  mean_log /= n_;
  for (int i = 0; i < n_; ++i) tmp2_(i) = std::exp(0.9 * (std::log(c_(i, i)) - mean_log));
  for (int k = 0; k < lambda_; ++k) {
    double pen = 0.0;
    for (int i = 0; i < n_; ++i) {
      const double r = s_(i, k) - std::clamp(s_(i, k), lo_(i), hi_(i));
      pen += gamma_(i) * r * r / tmp2_(i);
    }
    penalty2_(k) = pen;
  }
}

// The IQR of the finite values among v(0..λ) (NaN with fewer than two): the boundary weights'
// fitness scale of a generation, from its values or (branch and bound) from their lower bounds.
double CmaEs::iqr_of(const Eigen::Ref<const VecX>& v) {
  int finite = 0;
  for (int k = 0; k < lambda_; ++k) {
    if (std::isfinite(v(k))) scratch_(finite++) = v(k);
  }
  if (finite < 2) return std::numeric_limits<double>::quiet_NaN();
  double* first = scratch_.data();
  const int i1 = (finite - 1) / 4, i3 = (3 * (finite - 1)) / 4;
  std::nth_element(first, first + i1, first + finite);
  const double q1 = first[i1];
  std::nth_element(first, first + i3, first + finite);
  return first[i3] - q1;
}

void CmaEs::boundary_penalties(const Eigen::Ref<const VecX>& scale_from) {
  const double iqr = iqr_of(scale_from);
  if (std::isfinite(iqr)) record_fitness_scale(iqr);
  update_boundary_weights();
  compute_penalties();
}

bool CmaEs::mean_outside() const {
  for (int i = 0; i < n_; ++i)
    if (m_(i) < lo_(i) || m_(i) > hi_(i)) return true;
  return false;
}

void CmaEs::sort_by_fitness() {
  int* ord = order_.data();
  std::iota(ord, ord + lambda_, 0);
  std::sort(ord, ord + lambda_,
            [this](int a, int b) { return fit_(a) < fit_(b) || (fit_(a) == fit_(b) && a < b); });
}

void CmaEs::tell(const Eigen::Ref<const VecX>& f) {
  if (!asked_) throw std::logic_error("CmaEs::tell without ask");
  if (f.size() < lambda_) throw std::invalid_argument("CmaEs::tell: too few values");
  asked_ = false;
  // Non-finite values rank worst.
  for (int k = 0; k < lambda_; ++k) raw_f_(k) = std::isnan(f(k)) ? kInf : f(k);
  result_.evaluations += lambda_;
  int k_best = 0;
  for (int k = 1; k < lambda_; ++k) {
    if (raw_f_(k) < raw_f_(k_best)) k_best = k;
  }
  if (raw_f_(k_best) < result_.best_f) {
    result_.best_f = raw_f_(k_best);
    result_.best_x = x_.col(k_best);
  }

  // Ranking fitness: f at the repaired point plus the weighted squared repair distance (under
  // branch and bound, step() already computed the penalties from the bounds).
  for (int k = 0; k < lambda_; ++k) fit_(k) = raw_f_(k);
  if (bounded_) {
    if (!penalties_ready_) boundary_penalties(raw_f_.head(lambda_));
    for (int k = 0; k < lambda_; ++k) fit_(k) += penalty2_(k);
  }
  sort_by_fitness();
  int* ord = order_.data();
  // TolFun's range of this generation: all values, or under branch and bound the μ best (the
  // others may be bounds).
  if (penalties_ready_) {
    double lo = kInf, hi = -kInf;
    for (int r = 0; r < mu_; ++r) {
      lo = std::min(lo, raw_f_(ord[r]));
      hi = std::max(hi, raw_f_(ord[r]));
    }
    generation_range_ = hi - lo;
  } else {
    generation_range_ = raw_f_.head(lambda_).maxCoeff() - raw_f_.head(lambda_).minCoeff();
  }
  penalties_ready_ = false;

  // Flat fitness: escape a plateau by enlarging σ (Hansen's purecmaes).
  const int k70 = std::max(0, static_cast<int>(std::ceil(0.7 * lambda_)) - 1);
  const bool flat = fit_(ord[0]) == fit_(ord[k70]);

  // Weighted recombination: m ← m + σ·y_w (c_m = 1).
  y_w_.setZero();
  for (int i = 0; i < mu_; ++i) y_w_ += weights_(i) * y_.col(ord[i]);
  m_ += sigma_ * y_w_;

  // Cumulation for σ: p_σ uses C^{-1/2}·y_w = B·D⁻¹·Bᵀ·y_w.
  tmp_.noalias() = b_.transpose() * y_w_;
  tmp_.array() /= d_.array();
  tmp2_.noalias() = b_ * tmp_;
  p_sigma_ = (1.0 - c_sigma_) * p_sigma_ + std::sqrt(c_sigma_ * (2.0 - c_sigma_) * mu_eff_) * tmp2_;
  const double ps_norm = p_sigma_.norm();
  const double g = static_cast<double>(run_generation_ + 1);
  const bool h_sigma = ps_norm / std::sqrt(1.0 - std::pow(1.0 - c_sigma_, 2.0 * g)) <
                       (1.4 + 2.0 / (n_ + 1.0)) * chi_n_;
  // Cumulation for C, stalled (h_σ = 0) while ‖p_σ‖ is large.
  p_c_ = (1.0 - c_c_) * p_c_ + (h_sigma ? std::sqrt(c_c_ * (2.0 - c_c_) * mu_eff_) : 0.0) * y_w_;
  const double delta_h = (h_sigma ? 0.0 : 1.0) * c_c_ * (2.0 - c_c_);

  // Rank-one + rank-μ update of C (lower triangle; mirrored at the eigendecomposition).
  const double keep = 1.0 - c_1_ - c_mu_ + c_1_ * delta_h;
  for (int j = 0; j < n_; ++j) {
    for (int i = j; i < n_; ++i) c_(i, j) = keep * c_(i, j) + c_1_ * p_c_(i) * p_c_(j);
  }
  for (int r = 0; r < mu_; ++r) {
    const double w = c_mu_ * weights_(r);
    const double* y = y_.col(ord[r]).data();
    for (int j = 0; j < n_; ++j) {
      const double wyj = w * y[j];
      for (int i = j; i < n_; ++i) c_(i, j) += wyj * y[i];
    }
  }

  // Step-size control (CSA), the exponent capped at 1 for robustness.
  sigma_ *= std::exp(std::min(1.0, (c_sigma_ / d_sigma_) * (ps_norm / chi_n_ - 1.0)));
  if (flat) sigma_ *= std::exp(0.2 + c_sigma_ / d_sigma_);

  ++run_generation_;
  ++result_.generations;
  if (run_generation_ - last_eigen_generation_ >= eigen_gap_) update_eigensystem();

  // Best-f history for TolFun.
  const int len = std::min(tolfun_history(n_, lambda_), history_capacity_);
  best_hist_(best_hist_pos_) = raw_f_(k_best);
  best_hist_pos_ = (best_hist_pos_ + 1) % len;
  best_hist_len_ = std::min(best_hist_len_ + 1, len);
  // Best so far (all restarts) for the stagnation stop: the last K + 1 generations.
  const int stall_cap = static_cast<int>(stall_hist_.size());
  stall_hist_(stall_pos_) = result_.best_f;
  stall_pos_ = (stall_pos_ + 1) % stall_cap;
  stall_len_ = std::min(stall_len_ + 1, stall_cap);

  stop_ = check_termination();
  result_.final_lambda = lambda_;
  result_.final_sigma = sigma_;
  result_.restarts = restarts_;
  result_.reason = stop_;
}

void CmaEs::update_eigensystem() {
  last_eigen_generation_ = run_generation_;
  // Mirror the lower triangle, then C = B·D²·Bᵀ.
  for (int j = 0; j < n_; ++j) {
    for (int i = j + 1; i < n_; ++i) c_(j, i) = c_(i, j);
  }
  // Non-positive eigenvalues are rounding: floor them so the condition test ends the run.
  auto set_d = [&](const auto& eigenvalues) {
    const double max_ev = std::max(eigenvalues.maxCoeff(), 0.0);
    for (int i = 0; i < n_; ++i)
      d_(i) = std::sqrt(std::max(eigenvalues(i), max_ev * 1e-300 + 1e-300));
  };
  if (n_ <= kSmallDimension) {
    // Eigen's tridiagonal QR (about 4x faster than the Jacobi sweeps at n = 26).
    small_eigen_.compute(c_);  // copies C's lower triangle into its own fixed-max storage
    b_ = small_eigen_.eigenvectors();
    set_d(small_eigen_.eigenvalues());
    return;
  }
  // Larger n, cyclic Jacobi. Warm start: Bᵀ·C·B is nearly diagonal after a small C update, so
  // Jacobi needs a sweep or two, and C = (B·V)·Λ·(B·V)ᵀ. A periodic cold start keeps B
  // orthogonal to rounding level.
  if (decompositions_++ % 64 == 0) {
    jacobi_a_ = c_;
    jacobi_eigen(jacobi_a_, b_);
  } else {
    jacobi_tmp_.noalias() = c_.lazyProduct(b_);
    jacobi_a_.noalias() = b_.transpose().lazyProduct(jacobi_tmp_);
    for (int j = 0; j < n_; ++j) {
      for (int i = j + 1; i < n_; ++i) {
        jacobi_a_(i, j) = jacobi_a_(j, i) = 0.5 * (jacobi_a_(i, j) + jacobi_a_(j, i));
      }
    }
    jacobi_eigen(jacobi_a_, jacobi_v_);
    jacobi_tmp_.noalias() = b_.lazyProduct(jacobi_v_);
    b_.swap(jacobi_tmp_);
  }
  set_d(jacobi_a_.diagonal());
}

double CmaEs::condition() const {
  const double lo = d_.minCoeff(), hi = d_.maxCoeff();
  return (hi * hi) / (lo * lo);
}

CmaEsStop CmaEs::check_termination() {
  // Budget and target end the whole optimization.
  if (result_.best_f <= opt_.f_target) return CmaEsStop::kTargetReached;
  if (opt_.max_evaluations > 0 && result_.evaluations >= opt_.max_evaluations) {
    return CmaEsStop::kMaxEvaluations;
  }
  if (opt_.max_generations > 0 && result_.generations >= opt_.max_generations) {
    return CmaEsStop::kMaxGenerations;
  }
  // Good enough and stagnating: the best so far against the one K generations ago (the oldest
  // entry of the full ring, at the write position).
  if (opt_.stagnation_generations > 0 && result_.best_f <= opt_.stagnation_level &&
      stall_len_ == static_cast<int>(stall_hist_.size())) {
    const double old = stall_hist_(stall_pos_);
    if (old - result_.best_f <= opt_.stagnation_tolerance * std::abs(result_.best_f)) {
      return CmaEsStop::kStagnation;
    }
  }
  // TolFun: stagnating best values and a flat current generation.
  const int len = std::min(tolfun_history(n_, lambda_), history_capacity_);
  if (best_hist_len_ >= len) {
    const double hmin = best_hist_.head(len).minCoeff(), hmax = best_hist_.head(len).maxCoeff();
    if (hmax - hmin < opt_.f_tolerance && generation_range_ < opt_.f_tolerance) {
      return CmaEsStop::kFTolerance;
    }
  }
  // TolX (and a degenerate σ).
  if (!std::isfinite(sigma_) || sigma_ <= 0.0) return CmaEsStop::kSigmaTolerance;
  bool small = true;
  for (int i = 0; i < n_ && small; ++i) {
    small = sigma_ * std::sqrt(c_(i, i)) < opt_.sigma_tolerance &&
            sigma_ * std::abs(p_c_(i)) < opt_.sigma_tolerance;
  }
  if (small) return CmaEsStop::kSigmaTolerance;
  if (condition() > opt_.condition_limit) return CmaEsStop::kConditionLimit;
  return CmaEsStop::kRunning;
}

CmaEsStop CmaEs::step(Objective& objective) {
  ask();
  const Eigen::Ref<const MatX> X = x_.leftCols(lambda_);
  if (opt_.branch_and_bound && objective.bound_batch(X, lower_.head(lambda_))) {
    // Branch and bound: the boundary weights from the bounds' IQR (Hansen's rule reads the
    // values' IQR), so each candidate's penalty, its ranking offset, is known before the rest.
    if (bounded_)
      boundary_penalties(lower_.head(lambda_));
    else
      penalty2_.head(lambda_).setZero();
    penalties_ready_ = true;
    objective.complete_batch(penalty2_.head(lambda_), mu_, fit_.head(lambda_));
  } else {
    objective.evaluate_batch(X, fit_.head(lambda_));
  }
  tell(fit_.head(lambda_));
  return stop_;
}

bool CmaEs::is_global_stop(CmaEsStop reason) {
  return reason == CmaEsStop::kMaxEvaluations || reason == CmaEsStop::kMaxGenerations ||
         reason == CmaEsStop::kTargetReached || reason == CmaEsStop::kStagnation;
}

bool CmaEs::restart() {
  if (restarts_ >= opt_.max_restarts) return false;
  ++restarts_;
  const int lambda = grown_lambda(lambda_, opt_.restart_lambda_factor);
  reserve(lambda);
  configure(lambda);
  // IPOP: a fresh mean, uniform in the box when it is bounded.
  for (int i = 0; i < n_; ++i) {
    if (std::isfinite(lo_(i)) && std::isfinite(hi_(i))) {
      tmp_(i) = std::uniform_real_distribution<double>(lo_(i), hi_(i))(rng_);
    } else {
      tmp_(i) = start_mean_(i);
    }
  }
  reset_run(tmp_);
  result_.restarts = restarts_;
  result_.final_lambda = lambda_;
  return true;
}

VecX CmaEs::mean() const { return offset_ + scale_.cwiseProduct(m_); }

const CmaEsResult& CmaEs::minimize(Objective& objective, const Eigen::Ref<const VecX>& x0) {
  start(x0);
  return run(objective);
}

const CmaEsResult& CmaEs::minimize(Objective& objective, const Eigen::Ref<const VecX>& x0,
                                   const Eigen::Ref<const MatX>& c0) {
  start(x0, c0);
  return run(objective);
}

const CmaEsResult& CmaEs::run(Objective& objective) {
  for (;;) {
    const CmaEsStop reason = step(objective);
    if (reason == CmaEsStop::kRunning) continue;
    if (is_global_stop(reason) || !restart()) break;
  }
  result_.reason = stop_;
  return result_;
}

}  // namespace quadstep::optim
