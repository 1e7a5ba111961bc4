#include "quadstep/planners/decoupled/com_motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quadstep/planners/preview/preview_model.h"

namespace quadstep::planners::decoupled {
namespace {

constexpr int kCoeffs = 6;              // a quintic
constexpr int kPerPhase = 2 * kCoeffs;  // x and y

// Rows of a normalized-time quintic p(s) = Σ a_k s^k, s = t/T: position, velocity (d/dt) and
// acceleration at s.
void basis(double s, double T, double* pos, double* vel, double* acc) {
  double sp[kCoeffs];
  sp[0] = 1.0;
  for (int k = 1; k < kCoeffs; ++k) sp[k] = sp[k - 1] * s;
  for (int k = 0; k < kCoeffs; ++k) {
    pos[k] = sp[k];
    vel[k] = k >= 1 ? k * sp[k - 1] / T : 0.0;
    acc[k] = k >= 2 ? k * (k - 1) * sp[k - 2] / (T * T) : 0.0;
  }
}

// The normalized coefficients as a plan::Quintic in local time: c_k = a_k / T^k.
plan::Quintic to_quintic(const double* a, double T) {
  std::array<double, 6> c;
  double tk = 1.0;
  for (int k = 0; k < kCoeffs; ++k) {
    c[k] = a[k] / tk;
    tk *= T;
  }
  return plan::Quintic::from_coefficients(c, T);
}

}  // namespace

ComPlanner::ComPlanner(const ComParams& params)
    : p_(params),
      n_max_(kPerPhase * params.window_phases),
      eq_max_(6 * params.window_phases + 4),
      in_max_(4 * params.max_samples * params.window_phases),
      qp_(n_max_, eq_max_, in_max_) {
  H_.setZero(n_max_, n_max_);
  A_.setZero(eq_max_, n_max_);
  C_.setZero(in_max_, n_max_);
  g_.setZero(n_max_);
  b_.setZero(eq_max_);
  lo_.setZero(in_max_);
  hi_.setConstant(in_max_, std::numeric_limits<double>::infinity());
  seg_.resize(params.window_phases);
}

double ComPlanner::margin(const ComPhase& ph, const Vec2& q) {
  const preview::SupportEdges edges(ph.feet, ph.stance);
  if (edges.n == 0) return -std::numeric_limits<double>::infinity();
  std::array<double, 4> m;
  edges.margins(q, m);
  return *std::min_element(m.begin(), m.begin() + edges.n);
}

bool ComPlanner::solve_window(const ComState& s, const std::vector<ComPhase>& phases, int first,
                              int count, bool rest, int samples) {
  const int n = kPerPhase * count;
  const double hg = p_.body_height / p_.gravity;
  auto H = H_.topLeftCorner(n, n);
  H.setZero();
  g_.head(n).setZero();
  int m_eq = 0, m_in = 0;
  double pos[kCoeffs], vel[kCoeffs], acc[kCoeffs];
  double pos1[kCoeffs], vel1[kCoeffs], acc1[kCoeffs];
  const int last_of_plan = static_cast<int>(phases.size()) - 1;
  for (int w = 0; w < count; ++w) {
    const ComPhase& ph = phases[first + w];
    const double T = ph.duration;
    const int o = kPerPhase * w;
    // ∫‖c̈‖² dt = (1/T³) ∫₀¹ p''(s)² ds: entries i(i−1)j(j−1)/(i+j−3) (Kalakrishnan et al., xpp).
    for (int i = 2; i < kCoeffs; ++i)
      for (int j = 2; j < kCoeffs; ++j) {
        const double q =
            2.0 * p_.weight_acceleration * i * (i - 1) * j * (j - 1) / ((i + j - 3) * T * T * T);
        H(o + i, o + j) += q;
        H(o + kCoeffs + i, o + kCoeffs + j) += q;
      }
    // Tracking the body path (linear between the phase's end references) and the CoP rows at
    // the constraint instants s_k = k / (samples − 1). The support polygon shrinks from a quad to
    // a triangle at every swing's ends, and the triangle is the smaller, so a boundary instant is
    // constrained by its swing phase only (a four-leg phase's ends are its neighbours' ends);
    // the window's first instant is its fixed start; the plan's last instant is the rest pose.
    const preview::SupportEdges edges(ph.feet, ph.stance);
    const double wt = p_.weight_tracking / samples;
    for (int k = 0; k < samples; ++k) {
      const double sk = static_cast<double>(k) / (samples - 1);
      basis(sk, T, pos, vel, acc);
      const Vec2 ref = ph.ref_start + sk * (ph.ref_end - ph.ref_start);
      // The plan's last instant: the goal, held firmly.
      const double wk = rest && first + w == last_of_plan && k == samples - 1
                            ? wt + p_.weight_final
                            : wt;
      for (int a = 0; a < 2; ++a) {
        const int oa = o + a * kCoeffs;
        for (int i = 0; i < kCoeffs; ++i) {
          g_[oa + i] += -2.0 * wk * ref[a] * pos[i];
          for (int j = 0; j < kCoeffs; ++j) H(oa + i, oa + j) += 2.0 * wk * pos[i] * pos[j];
        }
      }
      const bool swing = ph.swing >= 0;
      const bool is_start = k == 0, is_end = k == samples - 1;
      if (is_start && (w == 0 || !swing)) continue;
      if (is_end && !swing && !(first + w == last_of_plan)) continue;
      // margin(q) = orient·(e × (q − v))/|e| ≥ r + extra, linear in q = c − (h/g) c̈.
      for (int e = 0; e < edges.n; ++e) {
        if (edges.len[e] < 1e-9) continue;
        const double nx = -edges.orient * edges.e[e].y() / edges.len[e];
        const double ny = edges.orient * edges.e[e].x() / edges.len[e];
        auto row = C_.row(m_in);
        row.head(n).setZero();
        for (int i = 0; i < kCoeffs; ++i) {
          const double cop_i = pos[i] - hg * acc[i];
          row[o + i] = nx * cop_i;
          row[o + kCoeffs + i] = ny * cop_i;
        }
        lo_[m_in] =
            p_.stability_margin + p_.extra_margin + nx * edges.v[e].x() + ny * edges.v[e].y();
        ++m_in;
      }
    }
    // Continuity of position, velocity and acceleration into the next phase (both axes).
    if (w + 1 < count) {
      const double T1 = phases[first + w + 1].duration;
      basis(1.0, T, pos, vel, acc);
      basis(0.0, T1, pos1, vel1, acc1);
      for (int a = 0; a < 2; ++a)
        for (const auto& [r0, r1] :
             {std::pair{pos, pos1}, std::pair{vel, vel1}, std::pair{acc, acc1}}) {
          auto row = A_.row(m_eq);
          row.head(n).setZero();
          for (int i = 0; i < kCoeffs; ++i) {
            row[o + a * kCoeffs + i] = r0[i];
            row[o + kPerPhase + a * kCoeffs + i] = -r1[i];
          }
          b_[m_eq++] = 0.0;
        }
    }
  }
  H.diagonal().array() += p_.regularization;
  // The window's start state.
  {
    basis(0.0, phases[first].duration, pos, vel, acc);
    for (int a = 0; a < 2; ++a) {
      const double target[3] = {s.pos[a], s.vel[a], s.acc[a]};
      const double* rows[3] = {pos, vel, acc};
      for (int r = 0; r < 3; ++r) {
        auto row = A_.row(m_eq);
        row.head(n).setZero();
        for (int i = 0; i < kCoeffs; ++i) row[a * kCoeffs + i] = rows[r][i];
        b_[m_eq++] = target[r];
      }
    }
  }
  // At rest at the plan's end.
  if (rest) {
    const int o = kPerPhase * (count - 1);
    basis(1.0, phases[first + count - 1].duration, pos, vel, acc);
    for (int a = 0; a < 2; ++a)
      for (const double* r : {vel, acc}) {
        auto row = A_.row(m_eq);
        row.head(n).setZero();
        for (int i = 0; i < kCoeffs; ++i) row[o + a * kCoeffs + i] = r[i];
        b_[m_eq++] = 0.0;
      }
  }
  qp_.reset_warm_start();
  const optim::QpStatus st = qp_.solve(H, g_.head(n), A_.topLeftCorner(m_eq, n), b_.head(m_eq),
                                       C_.topLeftCorner(m_in, n), lo_.head(m_in), hi_.head(m_in));
  ++report_.windows;
  report_.qp_iterations += qp_.iterations();
  if (st != optim::QpStatus::kOptimal) return false;
  const auto x = qp_.x();
  for (int w = 0; w < count; ++w) {
    const double T = phases[first + w].duration;
    seg_[w].x = to_quintic(x.data() + kPerPhase * w, T);
    seg_[w].y = to_quintic(x.data() + kPerPhase * w + kCoeffs, T);
  }
  return true;
}

double ComPlanner::check(const ComPhase& ph, const ComSegment& seg, bool skip_start) const {
  const int n = std::max(2, static_cast<int>(std::ceil(ph.duration / p_.verify_dt)) + 1);
  double least = std::numeric_limits<double>::infinity();
  for (int k = skip_start ? 1 : 0; k < n; ++k) {
    const double t = ph.duration * k / (n - 1);
    const Vec2 c(seg.x.pos(t), seg.y.pos(t)), a(seg.x.acc(t), seg.y.acc(t));
    least = std::min(least, margin(ph, cop(c, a)));
  }
  return least;
}

bool ComPlanner::plan(const ComState& start, std::vector<ComPhase>& phases, bool rest_at_end,
                      std::vector<ComSegment>& out, std::string& reason) {
  out.clear();
  report_ = ComReport{};
  report_.min_margin = std::numeric_limits<double>::infinity();
  ComState s = start;
  const int total = static_cast<int>(phases.size());
  int first = 0;
  while (first < total) {
    const int count = std::min(p_.window_phases, total - first);
    const bool last_window = first + count == total;
    const int keep = last_window ? count : std::min(p_.commit_phases, count);
    bool solved = false;
    int retries = 0;
    int samples = p_.samples;
    while (true) {
      if (!solve_window(s, phases, first, count, rest_at_end && last_window, samples)) {
        if (retries >= p_.max_retries) break;
        // No coefficients for these durations (paper Sec. VI-A): stretch the window's phases.
        for (int w = 0; w < count; ++w) phases[first + w].duration *= p_.retry_stretch;
        ++retries;
        ++report_.retries;
        continue;
      }
      // The dense check of the phases kept; between the instants the CoP may leave the
      // polygon: then more instants.
      double least = std::numeric_limits<double>::infinity();
      // (The plan's start state is given, not planned: its CoP is not checked.)
      for (int w = 0; w < keep; ++w)
        least = std::min(least, check(phases[first + w], seg_[w], first + w == 0));
      if (least >= p_.stability_margin - 1e-9) {
        solved = true;
        report_.min_margin = std::min(report_.min_margin, least);
        break;
      }
      if (samples >= p_.max_samples) break;
      samples = std::min(p_.max_samples, 2 * samples);
      ++report_.refinements;
    }
    if (!solved) {
      reason = "CoM QP: no CoP-feasible fifth-order CoM for phases " + std::to_string(first) + "-" +
               std::to_string(first + count - 1) + " of " + std::to_string(total) + " (after " +
               std::to_string(retries) + " duration stretches)";
      return false;
    }
    for (int w = 0; w < keep; ++w) out.push_back(seg_[w]);
    const ComSegment& e = seg_[keep - 1];
    const double T = phases[first + keep - 1].duration;
    s.pos = Vec2(e.x.pos(T), e.y.pos(T));
    s.vel = Vec2(e.x.vel(T), e.y.vel(T));
    s.acc = Vec2(e.x.acc(T), e.y.acc(T));
    first += keep;
  }
  return true;
}

}  // namespace quadstep::planners::decoupled
