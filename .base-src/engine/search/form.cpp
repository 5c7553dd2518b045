// FORM: the most probable failure point u* = argmin |u| subject to g(T(u)) = 0, in standard
// normal space, by the HL-RF iteration
//   u_{k+1} = [(grad g . u_k - g(u_k)) / |grad g|^2] grad g
// (Hasofer & Lind 1974; Rackwitz & Fiessler 1978). grad g by forward differences of kFormStepU
// (sigma units) evaluated in the same batch as g, so one iteration is one batch of n + 1 points.
// Where g is undefined at a new iterate (no number: the model failed there) the step is halved
// towards the last iterate, up to 10 times. beta = sign(g(0)) |u*|, Pf = Phi(-beta), and the
// importance factors alpha_i^2 with alpha = -grad g / |grad g| at u*.
//
// T(u) per variable (independent variables): normal mu + sigma u; lognormal exp(m + s u) with
// s^2 = ln(1 + (sigma/mu)^2), m = ln mu - s^2/2 (mean and sd of x itself); uniform
// a + (b - a) Phi(u); truncated normal mu + sigma Phi^-1(Phi(al) + Phi(u) (Phi(be) - Phi(al))).
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>

#include "engine/search/search.hpp"

namespace cablessail::engine::search {

double NormalCdf(double z) { return boost::math::cdf(boost::math::normal_distribution<>(), z); }

namespace {

double NormalQuantile(double p) {
  // Phi^-1 of a probability kept inside (0, 1), where Boost's quantile is finite.
  const double tiny = 1e-300;
  p = std::min(std::max(p, tiny), 1.0 - 1e-16);
  return boost::math::quantile(boost::math::normal_distribution<>(), p);
}

double Norm(const std::vector<double>& v) {
  return std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0));
}

}  // namespace

double FromStandardNormal(const Distribution& d, double u) {
  switch (d.kind) {
    case Distribution::Kind::kNormal:
      return d.mean + d.sd * u;
    case Distribution::Kind::kLognormal: {
      const double s2 = std::log1p((d.sd / d.mean) * (d.sd / d.mean));
      return std::exp(std::log(d.mean) - s2 / 2 + std::sqrt(s2) * u);
    }
    case Distribution::Kind::kUniform:
      return d.min + (d.max - d.min) * NormalCdf(u);
    case Distribution::Kind::kTruncatedNormal: {
      const double pa = NormalCdf((d.min - d.mean) / d.sd), pb = NormalCdf((d.max - d.mean) / d.sd);
      const double x = d.mean + d.sd * NormalQuantile(pa + NormalCdf(u) * (pb - pa));
      return std::min(std::max(x, d.min), d.max);
    }
  }
  return d.mean;
}

namespace {

struct Linearised {
  std::optional<double> g;
  std::vector<double> grad;
  Evaluation at;
  bool gradient_defined = true;
};

class Hlrf {
 public:
  Hlrf(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
       const Options& options, int& evaluations)
      : evaluate_(evaluate), vars_(variables), options_(options), evaluations_(evaluations) {}

  std::vector<double> Physical(const std::vector<double>& u) const {
    std::vector<double> x(u.size());
    for (size_t i = 0; i < u.size(); ++i) x[i] = FromStandardNormal(*vars_[i].distribution, u[i]);
    return x;
  }

  // g and its forward-difference gradient at u: one batch of n + 1 points.
  Linearised At(const std::vector<double>& u) {
    const size_t n = u.size();
    std::vector<std::vector<double>> points{Physical(u)};
    for (size_t i = 0; i < n; ++i) {
      auto v = u;
      v[i] += kFormStepU;
      points.push_back(Physical(v));
    }
    const auto es = evaluate_(points);
    evaluations_ += static_cast<int>(points.size());
    Linearised l;
    l.at = es[0];
    l.g = LimitState(es[0]);
    l.grad.assign(n, 0.0);
    for (size_t i = 0; i < n && l.g; ++i) {
      const auto gi = LimitState(es[i + 1]);
      if (!gi) {
        l.gradient_defined = false;
        continue;
      }
      l.grad[i] = (*gi - *l.g) / kFormStepU;
    }
    return l;
  }

  bool Budget() const {
    return evaluations_ + static_cast<int>(vars_.size()) + 1 <= options_.max_evaluations;
  }

  FormResult Run() {
    const size_t n = vars_.size();
    FormResult r;
    std::vector<double> u(n, 0.0);
    Linearised l = At(u);
    if (!l.g) {
      r.message =
          "the limit state has no number at the median design (a pass/fail-only or null "
          "constraint): FORM needs a numeric margin there";
      return Fill(r, u, l);
    }
    const double sign = *l.g >= 0 ? 1.0 : -1.0;
    while (r.iterations < 100 && Budget()) {
      const double gg = std::inner_product(l.grad.begin(), l.grad.end(), l.grad.begin(), 0.0);
      if (!l.gradient_defined || gg == 0.0) {
        r.message = "the limit state's gradient is zero or undefined at the iterate";
        break;
      }
      const double k =
          (std::inner_product(l.grad.begin(), l.grad.end(), u.begin(), 0.0) - *l.g) / gg;
      std::vector<double> next(n);
      for (size_t i = 0; i < n; ++i) next[i] = k * l.grad[i];
      Linearised ln = At(next);
      for (int halving = 0; !ln.g && halving < 10 && Budget(); ++halving) {
        for (size_t i = 0; i < n; ++i) next[i] = (u[i] + next[i]) / 2;
        ln = At(next);
      }
      ++r.iterations;
      if (!ln.g) {
        r.message = "the limit state stayed undefined after 10 step halvings";
        break;
      }
      std::vector<double> du(n);
      for (size_t i = 0; i < n; ++i) du[i] = next[i] - u[i];
      u = next;
      l = ln;
      if (Norm(du) <= std::max(options_.tolerance * Norm(u), 1e-10) &&
          std::abs(*l.g) <= options_.tolerance) {
        r.converged = true;
        r.message = "HL-RF converged: |du| and |g| within the tolerance";
        break;
      }
    }
    if (!r.converged && r.message.empty())
      r.message = "stopped at max_evaluations or 100 iterations";
    r.beta = sign * Norm(u);
    return Fill(r, u, l);
  }

 private:
  FormResult& Fill(FormResult& r, const std::vector<double>& u, const Linearised& l) {
    r.u = u;
    r.x = Physical(u);
    r.at = l.at;
    r.residual = l.g ? std::abs(*l.g) : 0.0;
    r.probability_of_failure = NormalCdf(-r.beta);
    const double norm = Norm(l.grad);
    r.importance.assign(u.size(), 0.0);
    for (size_t i = 0; i < u.size() && norm > 0; ++i)
      r.importance[i] = std::pow(l.grad[i] / norm, 2);
    return r;
  }

  const BatchEvaluator& evaluate_;
  const std::vector<Variable>& vars_;
  const Options& options_;
  int& evaluations_;
};

}  // namespace

FormResult RunForm(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                   const Options& options, int& evaluations) {
  return Hlrf(evaluate, variables, options, evaluations).Run();
}

}  // namespace cablessail::engine::search
