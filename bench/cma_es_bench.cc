// CMA-ES overhead per generation at the coupled planner's size (n = 26, Sec. IV-B), with a cheap
// objective so the solver's own cost (sampling, ranking, C update, eigendecomposition) shows.
#include <benchmark/benchmark.h>

#include "quadstep/optim/cma_es.h"

namespace {

using quadstep::VecX;
using quadstep::optim::CmaEs;
using quadstep::optim::CmaEsOptions;
using quadstep::optim::FunctionObjective;

double cheap(const Eigen::Ref<const VecX>& x) {
  double f = 0.0;
  for (int i = 0; i < x.size(); ++i) f += (i + 1.0) * x(i) * x(i);
  return f;
}

// One generation per iteration; arg 0 = λ (≤ 0: default), arg 1 = bounded, arg 2 = generations
// between eigendecompositions (CmaEsOptions::min_eigen_gap). The coupled planner runs λ 24 (warm
// and forward runs) and 48 (retries), both with gap 8 (config/coupled.yaml solver.*).
void BM_CmaEsGeneration(benchmark::State& state) {
  const int n = 26;
  CmaEsOptions opt;
  opt.lambda = static_cast<int>(state.range(0));
  opt.min_eigen_gap = state.range(2);
  opt.f_tolerance = 0.0;
  opt.sigma_tolerance = 0.0;
  opt.condition_limit = 1e300;
  if (state.range(1)) {
    opt.lower = VecX::Constant(n, -1.0);
    opt.upper = VecX::Constant(n, 1.0);
    opt.sigma0 = 0.85;  // the authors' setting, in the [0, 10] scaled box
  }
  CmaEs es(n, opt);
  FunctionObjective<double(const Eigen::Ref<const VecX>&)> obj(cheap);
  es.start(VecX::Constant(n, 0.5));
  long generations = 0;
  for (auto _ : state) {
    // Restart the run before σ underflows, so every iteration measures a normal generation.
    if (++generations % 200 == 0) es.start(VecX::Constant(n, 0.5));
    benchmark::DoNotOptimize(es.step(obj));
  }
  state.counters["lambda"] = es.lambda();
  state.counters["evals/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * es.lambda(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CmaEsGeneration)
    ->ArgsProduct({{-1, 64, 450, 1850}, {0, 1}, {0}})
    ->Args({24, 1, 8})
    ->Args({48, 1, 8})
    ->ArgNames({"lambda", "bounded", "eigen_gap"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
