// The WBC tick, the hot path of the controller: RobotModel update (M, h, Jacobians, J̇v) + QP
// build + QP solve + torques (33), on states near standing with 4 and 3 stance feet. Reports
// the median and the 99th percentile over the iterations, in µs (the 1 kHz budget is 1000 µs;
// the target is median ≤ 50 µs, p99 ≤ 200 µs).
#include <benchmark/benchmark.h>
#include <libalglib/optimization.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "quadstep/control/whole_body_controller.h"
#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;

// HyQ standing at its default posture on flat ground, and the reference that holds it there.
void standing(robot::RobotModel& model, control::RobotState& s, plan::Reference& ref) {
  s = control::RobotState{};
  s.q[2] = model.default_base_height();
  s.q[3] = 1.0;
  s.q.tail<kNumJoints>() = model.default_posture();
  model.update(s.q, s.v);
  ref = plan::Reference{};
  ref.phase_index = 0;
  ref.com_pos = model.com_position();
  for (Foot f : kFeet) ref.foot_pos[idx(f)] = model.foot_position(f);
}

void BM_WbcTick(benchmark::State& state) {
  const int stance_feet = static_cast<int>(state.range(0));
  const Config cfg = Config::load_default();
  robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  const auto terrain = terrain::TerrainSpec::load("flat");
  control::WholeBodyController wbc(model, terrain, control::WbcParams::from_config(cfg), 0.001);

  // A pool of perturbed standing states, so consecutive ticks differ as in closed loop.
  control::RobotState s0;
  plan::Reference ref;
  standing(model, s0, ref);
  for (int i = stance_feet; i < kNumLegs; ++i) ref.in_contact[i] = false;
  std::vector<control::RobotState> pool(64, s0);
  srand(1);
  for (auto& s : pool) {
    s.q.tail<kNumJoints>() += VecJ::Random() * 0.01;
    s.v = VecV::Random() * 0.05;
  }
  std::vector<double> us;
  us.reserve(1 << 20);
  VecJ tau;
  size_t k = 0;
  for (auto _ : state) {
    const auto& s = pool[k++ % pool.size()];
    const auto t0 = std::chrono::steady_clock::now();
    wbc.update(s, ref);
    wbc.torques(s, tau);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(tau.data());
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
  state.counters["qp_failures"] = static_cast<double>(wbc.stats().failures);
}
BENCHMARK(BM_WbcTick)->Arg(4)->Arg(3)->Unit(benchmark::kMicrosecond);

// The QP alone, on the exact problem the WBC builds standing on 4 feet (n = 30, 18 equalities,
// 44 two-sided rows): our solver (cold and warm) against ALGLIB's dense IPM, with the largest
// difference between their solutions reported.
struct WbcQp {
  MatX H, A, C;
  VecX g, b, lo, hi;
};
const WbcQp& wbc_qp() {
  static const WbcQp qp = [] {
    const Config cfg = Config::load_default();
    robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
    const auto terrain = terrain::TerrainSpec::load("flat");
    control::WholeBodyController wbc(model, terrain, control::WbcParams::from_config(cfg), 0.004);
    control::RobotState s;
    plan::Reference ref;
    standing(model, s, ref);
    s.v.setConstant(0.05);
    ref.com_pos += Vec3(0.01, -0.01, 0.0);
    wbc.update(s, ref);
    return WbcQp{wbc.qp_hessian(),   wbc.qp_eq_matrix(),  wbc.qp_ineq_matrix(), wbc.qp_gradient(),
                 wbc.qp_eq_vector(), wbc.qp_ineq_lower(), wbc.qp_ineq_upper()};
  }();
  return qp;
}

void run_our_qp(benchmark::State& state, bool warm) {
  const WbcQp& p = wbc_qp();
  optim::QpSolver::Options o;
  o.warm_start = warm;
  optim::QpSolver qp(static_cast<int>(p.H.rows()), static_cast<int>(p.A.rows()),
                     static_cast<int>(p.C.rows()), o);
  for (auto _ : state) {
    qp.solve(p.H, p.g, p.A, p.b, p.C, p.lo, p.hi);
    benchmark::DoNotOptimize(qp.objective());
  }
  state.counters["iterations"] = qp.iterations();
  state.counters["active"] = static_cast<double>(qp.active_set().size());
  state.counters["optimal"] = qp.status() == optim::QpStatus::kOptimal;
}
void BM_WbcQpOurs(benchmark::State& state) { run_our_qp(state, false); }
void BM_WbcQpOursWarm(benchmark::State& state) { run_our_qp(state, true); }

void BM_WbcQpAlglib(benchmark::State& state) {
  const WbcQp& p = wbc_qp();
  const int n = static_cast<int>(p.H.rows());
  const int me = static_cast<int>(p.A.rows()), mi = static_cast<int>(p.C.rows());
  alglib::minqpstate qp;
  alglib::minqpreport rep;
  alglib::minqpcreate(n, qp);
  alglib::real_2d_array h, c;
  alglib::real_1d_array g, al, au, scale, x;
  h.setlength(n, n);
  c.setlength(me + mi, n);
  g.setlength(n);
  al.setlength(me + mi);
  au.setlength(me + mi);
  scale.setlength(n);
  auto bound = [](double v) {
    return std::isinf(v) ? (v > 0 ? alglib::fp_posinf : alglib::fp_neginf) : v;
  };
  for (int i = 0; i < n; ++i) {
    scale[i] = 1.0;
    g[i] = p.g[i];
    for (int j = 0; j < n; ++j) h[i][j] = p.H(i, j);
  }
  for (int r = 0; r < me + mi; ++r) {
    for (int j = 0; j < n; ++j) c[r][j] = r < me ? p.A(r, j) : p.C(r - me, j);
    al[r] = r < me ? p.b[r] : bound(p.lo[r - me]);
    au[r] = r < me ? p.b[r] : bound(p.hi[r - me]);
  }
  alglib::minqpsetscale(qp, scale);
  alglib::minqpsetalgodenseipm(qp, 1e-10);
  for (auto _ : state) {
    alglib::minqpsetquadraticterm(qp, h, false);
    alglib::minqpsetlinearterm(qp, g);
    alglib::minqpsetlc2dense(qp, c, al, au, me + mi);
    alglib::minqpoptimize(qp);
    alglib::minqpresults(qp, x, rep);
    benchmark::DoNotOptimize(x[0]);
  }
  // Agreement with our solver on this problem.
  optim::QpSolver ours(n, me, mi);
  ours.solve(p.H, p.g, p.A, p.b, p.C, p.lo, p.hi);
  double diff = 0;
  for (int i = 0; i < n; ++i) diff = std::max(diff, std::abs(ours.x()[i] - x[i]));
  state.counters["max_abs_diff_vs_ours"] = diff;
  state.counters["alglib_ok"] = rep.terminationtype > 0;
}
BENCHMARK(BM_WbcQpOurs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcQpOursWarm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WbcQpAlglib)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
