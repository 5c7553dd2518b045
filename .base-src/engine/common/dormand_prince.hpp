// Dormand–Prince 5(4) embedded Runge–Kutta step with FSAL (J. R. Dormand, P. J. Prince, "A family
// of embedded Runge-Kutta formulae", J. Comp. Appl. Math. 6 (1980) 19-26; tableau and error
// weights as in Hairer, Nørsett, Wanner, Solving ODEs I, §II.5, DOPRI5). The caller owns step
// control; Step returns the scaled error norm max_i |e_i| / (atol + rtol·max(|y0_i|, |y1_i|)) over
// the first `controlled` states (later ones, e.g. quadratures, are integrated but not controlled).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace cablessail::engine {

template <std::size_t N>
class DormandPrince54 {
 public:
  using State = std::array<double, N>;

  DormandPrince54(double rtol, double atol, std::size_t controlled = N)
      : rtol_(rtol), atol_(atol), controlled_(controlled) {}

  // One step of size h from (y0, k1 = f(y0)) with rhs(y, dy); writes y1 and k7 = f(y1).
  template <typename Rhs>
  double Step(const Rhs& rhs, const State& y0, const State& k1, double h, State& y1, State& k7) {
    State tmp;
    for (std::size_t i = 0; i < N; ++i) tmp[i] = y0[i] + h * kA21 * k1[i];
    rhs(tmp, k2_);
    for (std::size_t i = 0; i < N; ++i) tmp[i] = y0[i] + h * (kA31 * k1[i] + kA32 * k2_[i]);
    rhs(tmp, k3_);
    for (std::size_t i = 0; i < N; ++i)
      tmp[i] = y0[i] + h * (kA41 * k1[i] + kA42 * k2_[i] + kA43 * k3_[i]);
    rhs(tmp, k4_);
    for (std::size_t i = 0; i < N; ++i) {
      tmp[i] = y0[i] + h * (kA51 * k1[i] + kA52 * k2_[i] + kA53 * k3_[i] + kA54 * k4_[i]);
    }
    rhs(tmp, k5_);
    for (std::size_t i = 0; i < N; ++i) {
      tmp[i] = y0[i] +
               h * (kA61 * k1[i] + kA62 * k2_[i] + kA63 * k3_[i] + kA64 * k4_[i] + kA65 * k5_[i]);
    }
    rhs(tmp, k6_);
    for (std::size_t i = 0; i < N; ++i) {
      y1[i] = y0[i] + h * (kB1 * k1[i] + kB3 * k3_[i] + kB4 * k4_[i] + kB5 * k5_[i] + kB6 * k6_[i]);
    }
    rhs(y1, k7);
    double err = 0.0;
    for (std::size_t i = 0; i < controlled_; ++i) {
      const double e = h * (kE1 * k1[i] + kE3 * k3_[i] + kE4 * k4_[i] + kE5 * k5_[i] +
                            kE6 * k6_[i] + kE7 * k7[i]);
      const double sc = atol_ + rtol_ * std::max(std::abs(y0[i]), std::abs(y1[i]));
      err = std::max(err, std::abs(e) / sc);
    }
    return err;
  }

 private:
  static constexpr double kA21 = 1.0 / 5.0;
  static constexpr double kA31 = 3.0 / 40.0, kA32 = 9.0 / 40.0;
  static constexpr double kA41 = 44.0 / 45.0, kA42 = -56.0 / 15.0, kA43 = 32.0 / 9.0;
  static constexpr double kA51 = 19372.0 / 6561.0, kA52 = -25360.0 / 2187.0,
                          kA53 = 64448.0 / 6561.0, kA54 = -212.0 / 729.0;
  static constexpr double kA61 = 9017.0 / 3168.0, kA62 = -355.0 / 33.0, kA63 = 46732.0 / 5247.0,
                          kA64 = 49.0 / 176.0, kA65 = -5103.0 / 18656.0;
  static constexpr double kB1 = 35.0 / 384.0, kB3 = 500.0 / 1113.0, kB4 = 125.0 / 192.0,
                          kB5 = -2187.0 / 6784.0, kB6 = 11.0 / 84.0;
  // Error weights: b − b̂ (5th- minus 4th-order weights), k7 the FSAL stage.
  static constexpr double kE1 = 71.0 / 57600.0, kE3 = -71.0 / 16695.0, kE4 = 71.0 / 1920.0,
                          kE5 = -17253.0 / 339200.0, kE6 = 22.0 / 525.0, kE7 = -1.0 / 40.0;

  double rtol_, atol_;
  std::size_t controlled_;
  State k2_{}, k3_{}, k4_{}, k5_{}, k6_{};
};

}  // namespace cablessail::engine
