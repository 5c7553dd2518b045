#include "engine/fk/fk_poly.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "engine/boom/sweep.hpp"
#include "engine/fit/polyfit.hpp"

namespace cablessail::engine::fk {

namespace {

constexpr const char* kComponentNames[7] = {"x1_m", "x2_m", "x3_m", "qw", "qx", "qy", "qz"};
constexpr double kR2RoundsToOne = 0.99995;

struct SolveFailure {
  std::string message;
};

// Solves the tensions in ascending order with warm starts; returns samples in ascending order.
std::vector<FkSample> SolveSorted(const FkPolySpec& spec, std::vector<double> tensions,
                                  const std::function<void()>& tick) {
  std::sort(tensions.begin(), tensions.end());
  std::vector<FkSample> out;
  out.reserve(tensions.size());
  boom::StaticsLoad load;
  load.tendons.push_back(spec.tendon);
  boom::SweepTension(
      spec.boom, load, 0, tensions, spec.model, spec.options,
      [&](std::size_t i, const boom::StaticsResult& r) {
        if (!r.verdict.converged) {
          std::ostringstream m;
          m << boom::ModelName(spec.model) << " did not converge at " << tensions[i]
            << " N: " << r.verdict.message;
          throw SolveFailure{m.str()};
        }
        out.push_back({tensions[i], r.tendon_displacement_m[0], r.tip.AsPoseVector()});
        tick();
        return true;
      });
  return out;
}

double Abscissa(const FkSample& s, FitAbscissa x) {
  return x == FitAbscissa::kTension ? s.tension_n : s.cable_displacement_m;
}

double Rmse(const std::vector<double>& c, const std::vector<FkSample>& samples, int component,
            FitAbscissa x) {
  double ss = 0.0;
  for (const auto& s : samples) {
    const double e = EvaluatePolynomial(c, Abscissa(s, x)) - s.pose[component];
    ss += e * e;
  }
  return samples.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(samples.size()));
}

double WorstRmse(const FkFit& f) {
  return std::max(f.rmse_uniform_random, f.rmse_chebyshev_random);
}

std::string Describe(const FkFit& f) {
  std::ostringstream o;
  o << kComponentNames[f.component] << " vs " << AbscissaName(f.x) << ", order " << f.order << ", "
    << SpacingName(f.nodes) << " nodes";
  return o.str();
}

FkChoice Choose(const FkPolySpec& spec, const std::vector<FkFit>& fits, int component) {
  std::vector<size_t> mine;
  for (size_t i = 0; i < fits.size(); ++i)
    if (fits[i].component == component) mine.push_back(i);
  auto best_by_rmse = [&](const std::vector<size_t>& candidates) {
    size_t best = candidates.front();
    for (size_t i : candidates) {
      const double a = WorstRmse(fits[i]), b = WorstRmse(fits[best]);
      if (a < b || (a == b && fits[i].order < fits[best].order)) best = i;
    }
    return best;
  };
  std::ostringstream reason;
  if (spec.selection == SelectionRule::kThesisR2) {
    int lowest = std::numeric_limits<int>::max();
    for (size_t i : mine)
      if (fits[i].r2 >= kR2RoundsToOne) lowest = std::min(lowest, fits[i].order);
    if (lowest != std::numeric_limits<int>::max()) {
      std::vector<size_t> same;
      for (size_t i : mine)
        if (fits[i].order == lowest && fits[i].r2 >= kR2RoundsToOne) same.push_back(i);
      const size_t best = best_by_rmse(same);
      reason << "thesis rule (§3.2.1): lowest order whose R² rounds to 1.0000 (R² >= 0.99995) is "
             << lowest << "; of the " << same.size()
             << " fits of that order, the lowest worst-case validation RMSE ("
             << WorstRmse(fits[best]) << "): " << Describe(fits[best]);
      return {component, best, reason.str()};
    }
    const size_t best = best_by_rmse(mine);
    reason << "thesis rule found no fit with R² >= 0.99995; fell back to the lowest worst-case "
              "validation RMSE ("
           << WorstRmse(fits[best]) << "): " << Describe(fits[best]);
    return {component, best, reason.str()};
  }
  const size_t best = best_by_rmse(mine);
  reason << "lowest worst-case (max of uniform- and Chebyshev-random) validation RMSE ("
         << WorstRmse(fits[best]) << "): " << Describe(fits[best]);
  return {component, best, reason.str()};
}

}  // namespace

std::string_view AbscissaName(FitAbscissa x) {
  return x == FitAbscissa::kTension ? "tension_n" : "cable_displacement_m";
}

std::string_view PoseComponentName(int index) { return kComponentNames[index]; }

std::optional<int> ParsePoseComponent(std::string_view name) {
  for (int i = 0; i < 7; ++i)
    if (name == kComponentNames[i]) return i;
  return std::nullopt;
}

FieldErrors FkPolySpec::Validate() const {
  FieldErrors errors;
  boom::StaticsLoad load;
  load.tendons.push_back(tendon);
  load.tendons[0].tension_n = tension_to_n;
  for (auto e : boom::ValidateStatics(boom, load, model, options)) {
    if (e.path.rfind("/load/tendons/0", 0) == 0) e.path = "/tendon" + e.path.substr(15);
    errors.push_back(std::move(e));
  }
  if (!std::isfinite(tension_from_n) || tension_from_n < 0.0)
    errors.push_back({"/tension_n/from", "must be >= 0"});
  if (!std::isfinite(tension_to_n) || tension_to_n <= tension_from_n)
    errors.push_back({"/tension_n/to", "must be > from"});
  std::set<int> seen;
  int highest = 0;
  for (size_t i = 0; i < orders.size(); ++i) {
    const std::string path = "/orders/" + std::to_string(i);
    if (orders[i] < 1 || orders[i] > kMaxPolyOrder)
      errors.push_back({path, "must be in 1.." + std::to_string(kMaxPolyOrder)});
    if (!seen.insert(orders[i]).second) errors.push_back({path, "repeats an order"});
    highest = std::max(highest, orders[i]);
  }
  if (orders.empty()) errors.push_back({"/orders", "must not be empty"});
  if (points < highest + 1)
    errors.push_back({"/tension_n/points",
                      "must be >= " + std::to_string(highest + 1) + " (highest order + 1)"});
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i] != Spacing::kUniform && nodes[i] != Spacing::kChebyshev)
      errors.push_back({"/nodes/" + std::to_string(i), "must be uniform or chebyshev"});
  }
  if (nodes.empty()) errors.push_back({"/nodes", "must not be empty"});
  if (components.empty()) errors.push_back({"/components", "must not be empty"});
  for (size_t i = 0; i < components.size(); ++i)
    if (components[i] < 0 || components[i] > 6)
      errors.push_back({"/components/" + std::to_string(i), "must be a pose component 0..6"});
  if (validation_points < 1) errors.push_back({"/validation_points", "must be >= 1"});
  if (!(unit_norm_tolerance > 0.0)) errors.push_back({"/unit_norm_tolerance", "must be > 0"});
  return errors;
}

double MaxUnitNormError(const std::vector<std::vector<double>>& polys, double from, double to,
                        int points, double* at_x) {
  double worst = 0.0, where = from;
  for (int i = 0; i < points; ++i) {
    const double x = points == 1 ? from : from + (to - from) * i / (points - 1);
    double norm2 = 0.0;
    for (const auto& c : polys) {
      const double q = EvaluatePolynomial(c, x);
      norm2 += q * q;
    }
    const double e = std::abs(norm2 - 1.0);
    if (e > worst) {
      worst = e;
      where = x;
    }
  }
  if (at_x) *at_x = where;
  return worst;
}

namespace {

// Unit quaternion: the chosen qw fit fixes abscissa, nodes and order; the other quaternion
// components fitted are taken with the same abscissa, nodes and order.
void CheckUnitNorm(const FkPolySpec& spec, FkPolyResult& result) {
  auto& check = result.unit_norm;
  const FkChoice* qw = nullptr;
  for (const auto& c : result.chosen)
    if (c.component == 3) qw = &c;
  if (!qw) {
    check.note = "qw not fitted: unit-norm check skipped";
  } else {
    const FkFit& base = result.fits[qw->fit_index];
    std::vector<std::vector<double>> polys;
    std::string used = "qw";
    for (const auto& f : result.fits) {
      if (f.component >= 3 && f.x == base.x && f.nodes == base.nodes && f.order == base.order) {
        polys.push_back(f.coefficients);
        if (f.component != 3) used += std::string(", ") + kComponentNames[f.component];
      }
    }
    size_t node_set = 0;
    for (size_t n = 0; n < spec.nodes.size(); ++n)
      if (spec.nodes[n] == base.nodes) node_set = n;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& s : result.node_samples[node_set]) {
      lo = std::min(lo, Abscissa(s, base.x));
      hi = std::max(hi, Abscissa(s, base.x));
    }
    check.checked = true;
    check.x = base.x;
    check.nodes = base.nodes;
    check.max_abs_error = MaxUnitNormError(polys, lo, hi, spec.unit_norm_check_points, &check.at_x);
    check.within_tolerance = check.max_abs_error <= spec.unit_norm_tolerance;
    std::ostringstream note;
    note << "order-" << base.order << " fits of " << used << " vs " << AbscissaName(base.x) << " ("
         << SpacingName(base.nodes) << " nodes) on [" << lo << ", " << hi << "], "
         << spec.unit_norm_check_points << " points; components not fitted count as 0";
    check.note = note.str();
  }
}

}  // namespace

FkPolyResult RunFkPoly(const FkPolySpec& spec, const ProgressCallback& progress) {
  FkPolyResult result;
  const double total_solves =
      static_cast<double>(spec.points * spec.nodes.size() + 2 * spec.validation_points);
  auto tick = [&] {
    ++result.solves;
    if (progress && result.solves % 16 == 0 && !progress(0.95 * result.solves / total_solves))
      throw Cancelled{};
  };
  try {
    for (Spacing nodes : spec.nodes) {
      result.node_samples.push_back(SolveSorted(
          spec, SamplePoints(nodes, spec.tension_from_n, spec.tension_to_n, spec.points, spec.seed),
          tick));
    }
    result.uniform_random = SolveSorted(
        spec,
        UniformRandom(spec.tension_from_n, spec.tension_to_n, spec.validation_points, spec.seed),
        tick);
    result.chebyshev_random = SolveSorted(spec,
                                          ChebyshevRandom(spec.tension_from_n, spec.tension_to_n,
                                                          spec.validation_points, spec.seed + 1),
                                          tick);
  } catch (const SolveFailure& failure) {
    result.verdict = {false, result.solves, 0.0, failure.message};
    return result;
  }

  for (size_t n = 0; n < spec.nodes.size(); ++n) {
    const auto& samples = result.node_samples[n];
    for (int component : spec.components) {
      std::vector<double> y(samples.size());
      for (size_t i = 0; i < samples.size(); ++i) y[i] = samples[i].pose[component];
      for (FitAbscissa xa : {FitAbscissa::kTension, FitAbscissa::kCableDisplacement}) {
        std::vector<double> x(samples.size());
        for (size_t i = 0; i < samples.size(); ++i) x[i] = Abscissa(samples[i], xa);
        for (int order : spec.orders) {
          FieldErrors errors;
          auto fit = FitPolynomial(x, y, order, errors);
          if (!fit) {
            result.verdict = {false, result.solves, 0.0,
                              "fit of " + std::string(kComponentNames[component]) + " vs " +
                                  std::string(AbscissaName(xa)) + " at order " +
                                  std::to_string(order) + ": " +
                                  (errors.empty() ? "failed" : errors[0].message)};
            return result;
          }
          FkFit f;
          f.component = component;
          f.x = xa;
          f.nodes = spec.nodes[n];
          f.order = order;
          f.coefficients = fit->coefficients;
          f.r2 = fit->r2;
          f.condition_number = fit->condition_number;
          f.rmse_uniform_random = Rmse(f.coefficients, result.uniform_random, component, xa);
          f.rmse_chebyshev_random = Rmse(f.coefficients, result.chebyshev_random, component, xa);
          result.fits.push_back(std::move(f));
        }
      }
    }
  }
  for (int component : spec.components)
    result.chosen.push_back(Choose(spec, result.fits, component));

  CheckUnitNorm(spec, result);
  result.verdict = {true, result.solves, 0.0,
                    std::to_string(result.solves) + " statics solves converged"};
  if (progress && !progress(1.0)) throw Cancelled{};
  return result;
}

}  // namespace cablessail::engine::fk
