#include "quadstep/optim/random.h"

namespace quadstep::optim {

ZigguratNormal::ZigguratNormal() {
  // Layers of equal area V under f(x) = e^{−x²/2}: the base layer is the strip under f(R) plus
  // the tail, so its pseudo-width is V / f(R); each next edge solves
  // f(x_i) = f(x_{i−1}) + V / x_{i−1}.
  constexpr double kArea = 9.91256303526217e-3;  // V for 128 layers and R (Doornik, Marsaglia)
  const double f_r = std::exp(-0.5 * kTailStart * kTailStart);
  x_[0] = kArea / f_r;
  x_[1] = kTailStart;
  for (int i = 2; i < kLayers; ++i)
    x_[i] = std::sqrt(-2.0 * std::log(kArea / x_[i - 1] + std::exp(-0.5 * x_[i - 1] * x_[i - 1])));
  x_[kLayers] = 0.0;
  for (int i = 0; i < kLayers; ++i) ratio_[i] = x_[i + 1] / x_[i];
}

}  // namespace quadstep::optim
