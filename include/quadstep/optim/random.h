#pragma once
// Random variates for CMA-ES: a fast 64-bit generator and standard normals.
//
// Xoshiro256PlusPlus: Blackman & Vigna's xoshiro256++ ("Scrambled linear pseudorandom number
// generators", 2021), 256 bits of state seeded through splitmix64, about 1 ns a draw (the
// standard library's mt19937_64 took a sixth of a CMA-ES generation's own time at n = 26,
// λ = 64). A UniformRandomBitGenerator, so the <random> distributions take it.
//
// ZigguratNormal: standard normal variates by the ziggurat method (Marsaglia & Tsang 2000, in
// Doornik's 2005 form "An improved ziggurat method to generate normal random samples": 128
// layers, a 53-bit uniform and the layer index from one 64-bit draw). About 4× faster than
// std::normal_distribution's polar method, which spent most of a CMA-ES generation's sampling.
//
// tests/optim/random_test.cc checks the bits and uniforms, and the normals' moments, CDF and
// tail against the normal law.
#include <array>
#include <cmath>
#include <cstdint>

namespace quadstep::optim {

class Xoshiro256PlusPlus {
 public:
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  explicit Xoshiro256PlusPlus(std::uint64_t seed = 1) { this->seed(seed); }
  // The four state words from splitmix64 of the seed (never all zero).
  void seed(std::uint64_t seed) {
    for (std::uint64_t& w : s_) {
      seed += 0x9e3779b97f4a7c15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  result_type operator()() {
    const std::uint64_t out = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return out;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

class ZigguratNormal {
 public:
  ZigguratNormal();
  // One N(0, 1) draw from a 64-bit uniform random bit generator (Xoshiro256PlusPlus,
  // std::mt19937_64).
  template <typename Engine>
  double operator()(Engine& g) {
    for (;;) {
      const std::uint64_t bits = g();
      const int i = static_cast<int>(bits & 0x7f);  // layer
      // Signed uniform in (−1, 1) from the top 53 bits.
      // (Through int64: the 53-bit value converts in one instruction, exactly as from uint64.)
      const double u =
          2.0 * ((static_cast<double>(static_cast<std::int64_t>(bits >> 11)) + 0.5) * 0x1.0p-53) -
          1.0;
      // Inside the layer's rectangle under the next one: accept at once (~99 %).
      if (std::abs(u) < ratio_[i]) return u * x_[i];
      if (i == 0) return tail(g, u < 0.0);
      // The wedge between the rectangle and the density.
      const double xx = u * x_[i];
      const double f0 = std::exp(-0.5 * (x_[i] * x_[i] - xx * xx));
      const double f1 = std::exp(-0.5 * (x_[i + 1] * x_[i + 1] - xx * xx));
      if (f1 + uniform(g) * (f0 - f1) < 1.0) return xx;
    }
  }

  static constexpr int kLayers = 128;
  static constexpr double kTailStart = 3.442619855899;  // R: where the base layer's tail begins

 private:
  template <typename Engine>
  static double uniform(Engine& g) {  // in (0, 1)
    return (static_cast<double>(static_cast<std::int64_t>(g() >> 11)) + 0.5) * 0x1.0p-53;
  }
  // Beyond R (Marsaglia 1964): x = R + a with a ~ Exp(R) accepted with probability e^{−a²/2}.
  template <typename Engine>
  static double tail(Engine& g, bool negative) {
    double a, b;
    do {
      a = -std::log(uniform(g)) / kTailStart;
      b = -std::log(uniform(g));
    } while (b + b < a * a);
    return negative ? -(kTailStart + a) : kTailStart + a;
  }

  std::array<double, kLayers + 1> x_{};  // layer edges, x_[0] the base layer's pseudo-width
  std::array<double, kLayers> ratio_{};  // x_[i + 1] / x_[i]
};

}  // namespace quadstep::optim
