// Kind fk_poly (thesis §3.2): polynomial forward kinematics of one tendon's boom, fitted against
// tension and against cable-length change on uniform or Chebyshev nodes (engine/fk/fk_poly).
// The result carries the fits, the tables in the layout of thesis Tables 3.1-3.7, the chosen
// polynomial per component and the unit-quaternion check.
#include <set>
#include <sstream>

#include "engine/fk/fk_poly.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/estimator_specs.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {

namespace fk = engine::fk;

fk::FkPolySpec FkPolySpecFromJson(const json& spec) {
  fk::FkPolySpec s;
  s.boom = BoomFromJson(spec["boom"]);
  s.model = ModelFromJson(spec["model"]);
  s.tendon = TendonFromJson(spec["tendon"]);
  s.tension_from_n = spec["tension_n"]["from"];
  s.tension_to_n = spec["tension_n"]["to"];
  s.points = spec["tension_n"]["points"];
  s.nodes.clear();
  for (const auto& n : spec["nodes"]) {
    engine::Spacing sp = engine::Spacing::kUniform;
    engine::ParseSpacing(n.get<std::string>(), sp);
    s.nodes.push_back(sp);
  }
  s.orders = spec["orders"].get<std::vector<int>>();
  s.components.clear();
  for (const auto& c : spec["components"])
    s.components.push_back(fk::ParsePoseComponent(c.get<std::string>()).value_or(0));
  s.validation_points = spec["validation_points"];
  s.seed = spec["seed"];
  s.selection = spec["selection"] == "validation_rmse" ? fk::SelectionRule::kValidationRmse
                                                       : fk::SelectionRule::kThesisR2;
  s.unit_norm_tolerance = spec["unit_norm_tolerance"];
  return s;
}

namespace {

using engine::FieldErrors;

std::string Label(int component, fk::FitAbscissa x) {
  static const char* labels[7] = {"x1 (m)", "x2 (m)", "x3 (m)", "qw", "qx", "qy", "qz"};
  return std::string(labels[component]) +
         (x == fk::FitAbscissa::kTension ? " vs. cable tension (N)" : " vs. Δ cable length (m)");
}

json FitJson(const fk::FkFit& f) {
  return {
      {"y", fk::PoseComponentName(f.component)},
      {"x", fk::AbscissaName(f.x)},
      {"nodes", engine::SpacingName(f.nodes)},
      {"order", f.order},
      {"coefficients", f.coefficients},
      {"r2", f.r2},
      {"rmse",
       {{"uniform_random", f.rmse_uniform_random}, {"chebyshev_random", f.rmse_chebyshev_random}}},
      {"condition_number", f.condition_number}};
}

std::string Equation(const fk::FkFit& f) {
  std::ostringstream o;
  o.precision(5);
  const char* var = f.x == fk::FitAbscissa::kTension ? "T" : "l";
  o << fk::PoseComponentName(f.component) << " =";
  for (int j = static_cast<int>(f.coefficients.size()) - 1; j >= 0; --j) {
    const double c = f.coefficients[j];
    o << (c < 0 ? " - " : (j == static_cast<int>(f.coefficients.size()) - 1 ? " " : " + "))
      << std::abs(c);
    if (j >= 1) o << " " << var;
    if (j >= 2) o << "^" << j;
  }
  return o.str();
}

// One table in the layout of thesis Tables 3.1/3.2/3.4/3.5/3.7: a row per (component, abscissa),
// a column per order.
json MetricTable(const std::string& title, const fk::FkPolySpec& spec,
                 const std::vector<fk::FkFit>& fits, engine::Spacing nodes,
                 double (*metric)(const fk::FkFit&)) {
  json columns = {"function"};
  for (int order : spec.orders) columns.push_back("order " + std::to_string(order));
  json rows = json::array();
  for (int component : spec.components) {
    for (auto x : {fk::FitAbscissa::kTension, fk::FitAbscissa::kCableDisplacement}) {
      json row = {Label(component, x)};
      for (int order : spec.orders) {
        for (const auto& f : fits) {
          if (f.component == component && f.x == x && f.nodes == nodes && f.order == order)
            row.push_back(metric(f));
        }
      }
      rows.push_back(std::move(row));
    }
  }
  return {{"title", title},
          {"nodes", engine::SpacingName(nodes)},
          {"columns", columns},
          {"rows", rows}};
}

json SamplesTable(const std::vector<fk::FkSample>& samples) {
  json rows = json::array();
  for (const auto& s : samples) {
    json row = {s.tension_n, s.cable_displacement_m};
    for (int i = 0; i < 7; ++i) row.push_back(s.pose[i]);
    rows.push_back(std::move(row));
  }
  return {{"columns",
           {"tension_n", "cable_displacement_m", "x1_m", "x2_m", "x3_m", "qw", "qx", "qy", "qz"}},
          {"rows", rows}};
}

class FkPolyKind final : public JobKind {
 public:
  FkPolyKind()
      : JobKind("fk_poly",
                "Polynomial forward kinematics vs tension and cable-length change (thesis §3.2)",
                600) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    NormalizeBoomJson(spec["boom"], "/boom", errors);
    std::set<std::string> seen;
    for (size_t i = 0; i < spec["nodes"].size(); ++i) {
      if (!seen.insert(spec["nodes"][i].get<std::string>()).second)
        errors.push_back({"/nodes/" + std::to_string(i), "repeats a node set"});
    }
    seen.clear();
    for (size_t i = 0; i < spec["components"].size(); ++i) {
      if (!seen.insert(spec["components"][i].get<std::string>()).second)
        errors.push_back({"/components/" + std::to_string(i), "repeats a component"});
    }
    if (!errors.empty()) return;
    spec["tendon"].erase("tension_n");
    for (auto& e : FkPolySpecFromJson(spec).Validate()) errors.push_back(std::move(e));
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const auto s = FkPolySpecFromJson(spec);
    const auto r = fk::RunFkPoly(s, context.progress);
    if (!r.verdict.converged) throw JobFailure{"did_not_converge", r.verdict.message};

    json fits = json::array();
    for (const auto& f : r.fits) fits.push_back(FitJson(f));
    json tables = json::array();
    for (auto nodes : s.nodes) {
      const bool uniform = nodes == engine::Spacing::kUniform;
      tables.push_back(MetricTable(
          std::string("R² on the fit data (layout of Table ") + (uniform ? "3.1" : "3.4") + ")", s,
          r.fits, nodes, [](const fk::FkFit& f) { return f.r2; }));
      tables.push_back(
          MetricTable(std::string("RMSE on uniform-random validation data (layout of Table ") +
                          (uniform ? "3.2" : "3.5") + ")",
                      s, r.fits, nodes, [](const fk::FkFit& f) { return f.rmse_uniform_random; }));
      tables.push_back(MetricTable(
          std::string("RMSE on Chebyshev-random validation data (layout of Table 3.7, ") +
              (uniform ? "uniform" : "Chebyshev") + " data)",
          s, r.fits, nodes, [](const fk::FkFit& f) { return f.rmse_chebyshev_random; }));
    }
    json chosen = json::array();
    for (const auto& c : r.chosen) {
      const auto& f = r.fits[c.fit_index];
      chosen.push_back({{"y", fk::PoseComponentName(c.component)},
                        {"fit", FitJson(f)},
                        {"equation", Equation(f)},
                        {"reason", c.reason}});
    }
    const auto& u = r.unit_norm;
    json unit_norm = {{"checked", u.checked},
                      {"within_tolerance", u.checked ? json(u.within_tolerance) : json(nullptr)},
                      {"tolerance", s.unit_norm_tolerance},
                      {"max_abs_error", u.checked ? json(u.max_abs_error) : json(nullptr)},
                      {"at_x", u.checked ? json(u.at_x) : json(nullptr)},
                      {"x", fk::AbscissaName(u.x)},
                      {"nodes", engine::SpacingName(u.nodes)},
                      {"note", u.note}};
    json data = json::array();
    for (size_t n = 0; n < s.nodes.size(); ++n)
      data.push_back(
          {{"nodes", engine::SpacingName(s.nodes[n])}, {"table", SamplesTable(r.node_samples[n])}});

    std::ostringstream summary;
    summary << r.fits.size() << " fits (" << spec["model"].get<std::string>() << ", " << r.solves
            << " solves);";
    for (const auto& c : r.chosen) {
      const auto& f = r.fits[c.fit_index];
      summary << " " << fk::PoseComponentName(c.component) << ": order " << f.order << " vs "
              << fk::AbscissaName(f.x) << " (" << engine::SpacingName(f.nodes) << ");";
    }
    if (u.checked)
      summary << " |q|²-1 max " << u.max_abs_error
              << (u.within_tolerance ? " within " : " exceeds ") << s.unit_norm_tolerance;
    return {{"fits", fits},
            {"tables", tables},
            {"chosen", chosen},
            {"unit_norm", unit_norm},
            {"data", data},
            {"validation",
             {{"points", s.validation_points},
              {"seed_uniform_random", s.seed},
              {"seed_chebyshev_random", s.seed + 1}}},
            {"verdict", VerdictToJson(r.verdict)},
            {"summary", summary.str()}};
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeFkPolyKind() { return std::make_unique<FkPolyKind>(); }

}  // namespace cablessail::jobs
