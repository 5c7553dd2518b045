// Kind poly_fit (thesis §3.2): least-squares polynomial fits of named series against x, and the
// best order of each (engine::SelectPolynomialOrder, engine/fit/polyfit.hpp: lowest validation
// RMSE when validation data is given, otherwise lowest BIC on the fit data).
#include <set>

#include "engine/fit/polyfit.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;

class PolyFitKind final : public JobKind {
 public:
  PolyFitKind()
      : JobKind("poly_fit", "Least-squares polynomial fits of named series (thesis §3.2)", 60) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    const auto x = spec["x"].get<std::vector<double>>();
    CheckSeriesLengths(spec["y"], x.size(), "/y", "/x", errors);
    if (spec.contains("validation")) {
      const auto vx = spec["validation"]["x"].get<std::vector<double>>();
      CheckSeriesLengths(spec["validation"]["y"], vx.size(), "/validation/y", "/validation/x",
                         errors);
      for (auto it = spec["y"].begin(); it != spec["y"].end(); ++it) {
        if (!spec["validation"]["y"].contains(it.key())) {
          errors.push_back(
              {"/validation/y/" + it.key(), "is required: y has a series of that name"});
        }
      }
      for (auto it = spec["validation"]["y"].begin(); it != spec["validation"]["y"].end(); ++it) {
        if (!spec["y"].contains(it.key())) {
          errors.push_back({"/validation/y/" + it.key(), "has no series of that name in y"});
        }
      }
    }
    const std::set<double> distinct(x.begin(), x.end());
    std::set<int> seen;
    const auto& orders = spec["orders"];
    for (size_t i = 0; i < orders.size(); ++i) {
      const int order = orders[i].get<int>();
      const std::string path = "/orders/" + std::to_string(i);
      if (!seen.insert(order).second)
        errors.push_back({path, "repeats order " + std::to_string(order)});
      if (static_cast<int>(distinct.size()) < order + 1) {
        errors.push_back({path, "order " + std::to_string(order) + " needs at least " +
                                    std::to_string(order + 1) + " distinct x values, /x has " +
                                    std::to_string(distinct.size())});
      }
    }
    if (!errors.empty()) return;
    // Numerical rank deficiency that the distinct count cannot see (points clustered below
    // double resolution once scaled) is caught here, at submission: one QR at the highest order.
    size_t highest = 0;
    for (size_t i = 1; i < orders.size(); ++i) {
      if (orders[i].get<int>() > orders[highest].get<int>()) highest = i;
    }
    const auto y = spec["y"].begin().value().get<std::vector<double>>();
    FieldErrors fit_errors;
    if (!engine::FitPolynomial(x, y, orders[highest].get<int>(), fit_errors)) {
      for (auto& e : fit_errors)
        errors.push_back({"/orders/" + std::to_string(highest), e.message});
    }
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const auto x = spec["x"].get<std::vector<double>>();
    const bool has_validation = spec.contains("validation");
    std::vector<double> vx;
    if (has_validation) vx = spec["validation"]["x"].get<std::vector<double>>();
    const auto orders = spec["orders"].get<std::vector<int>>();
    json fits = json::array(), best = json::object();
    const double total = static_cast<double>(spec["y"].size() * orders.size());
    int done = 0;
    for (auto it = spec["y"].begin(); it != spec["y"].end(); ++it) {
      const auto y = it.value().get<std::vector<double>>();
      std::vector<double> vy;
      if (has_validation) vy = spec["validation"]["y"][it.key()].get<std::vector<double>>();
      FieldErrors errors;
      const auto selection = engine::SelectPolynomialOrder(
          x, y, orders, vx, vy, errors, [&] { return context.progress(++done / total); });
      if (selection.failed) {
        throw JobFailure{"invalid_spec", "fit of " + it.key() + " at order " +
                                             std::to_string(orders[*selection.failed]) + ": " +
                                             errors[0].message};
      }
      for (const auto& fit : selection.fits) {
        fits.push_back(
            {{"y", it.key()},
             {"order", fit.order},
             {"coefficients", fit.coefficients},
             {"r2", fit.r2},
             {"rmse_fit", fit.rmse_fit},
             {"rmse_validation", fit.rmse_validation ? json(*fit.rmse_validation) : json(nullptr)},
             {"condition_number", fit.condition_number}});
      }
      best[it.key()] = selection.best_order;
    }
    const std::string rule = has_validation ? engine::kValidationRule : engine::kBicRule;
    std::string summary = std::to_string(fits.size()) + " fits of " +
                          std::to_string(spec["y"].size()) + " series on " +
                          std::to_string(x.size()) + " points; best order";
    for (auto it = best.begin(); it != best.end(); ++it) {
      summary += " " + it.key() + "=" + std::to_string(it.value().get<int>());
    }
    summary += " (" + rule + ")";
    return {{"fits", fits}, {"best", best}, {"best_rule", rule}, {"summary", summary}};
  }

 private:
  static void CheckSeriesLengths(const json& named, size_t n, const std::string& path,
                                 const std::string& x_path, FieldErrors& errors) {
    for (auto it = named.begin(); it != named.end(); ++it) {
      if (it.value().size() != n) {
        errors.push_back({path + "/" + it.key(), "must have as many values as " + x_path + " (" +
                                                     std::to_string(n) + "), has " +
                                                     std::to_string(it.value().size())});
      }
    }
  }
};

}  // namespace

std::unique_ptr<JobKind> MakePolyFitKind() { return std::make_unique<PolyFitKind>(); }

}  // namespace cablessail::jobs
