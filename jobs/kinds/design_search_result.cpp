// design_search: which engine search a goal takes, and the result document (the answer with the
// evaluations' key outputs, binding, sensitivity, convergence, trace; FORM's beta and Pf).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jobs/kinds/design_search.hpp"

namespace cablessail::jobs::design {
namespace {

namespace search = engine::search;

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json OptNum(const std::optional<double>& v) { return v ? Num(*v) : json(nullptr); }

std::vector<search::Variable> Variables(const DesignProblem& p) {
  std::vector<search::Variable> out;
  for (const auto& v : p.variables) out.push_back(v.v);
  return out;
}

std::vector<double> Start(const DesignProblem& p) {
  std::vector<double> x;
  for (const auto& v : p.variables) {
    double s = v.v.start.value_or((v.v.min + v.v.max) / 2);
    if (v.v.integer) s = std::round(s);
    x.push_back(s);
  }
  return x;
}

json Named(const DesignProblem& p, const std::vector<double>& x) {
  json out = json::object();
  for (size_t i = 0; i < x.size() && i < p.variables.size(); ++i)
    out[p.variables[i].v.name] = VariableValue(p.variables[i].v, x[i]);
  return out;
}

// Active bounds and constraints at the answer: a variable within 10 tolerances (of its range) of
// a bound; a numeric check with |margin| <= max(1e-3, 10 tolerance); a check that holds at the
// answer but not at the boundary's other side or at a sensitivity step.
json Binding(const DesignProblem& p, const search::SearchResult& r,
             const std::vector<search::Evaluation>& nearby) {
  json out = json::array();
  for (size_t i = 0; i < p.variables.size(); ++i) {
    const auto& v = p.variables[i].v;
    const double near = std::max(10 * p.tolerance * (v.max - v.min), v.integer ? 0.5 : 0.0);
    if (std::abs(r.x[i] - v.min) <= near) out.push_back(v.name + " min");
    if (std::abs(r.x[i] - v.max) <= near) out.push_back(v.name + " max");
  }
  const double tight = std::max(1e-3, 10 * p.tolerance);
  for (size_t j = 0; j < p.checks.size(); ++j) {
    bool active = r.at.margins[j] && std::abs(*r.at.margins[j]) <= tight;
    for (const auto& e : nearby) active = active || (r.at.holds[j] && !e.holds[j]);
    if (active) out.push_back(p.checks[j].name);
  }
  return out;
}

json SensitivityJson(const DesignProblem& p, const search::Sensitivity& s, const json& binding) {
  json objective = json::object(), constraints = json::object();
  const double sign = p.goal.kind == Goal::Kind::kMaximize ? -1.0 : 1.0;
  for (size_t i = 0; i < p.variables.size(); ++i)
    objective[p.variables[i].v.name] = s.objective[i] ? Num(sign * *s.objective[i]) : json(nullptr);
  for (size_t j = 0; j < p.checks.size(); ++j) {
    if (p.checks[j].op == Check::Op::kEquals) continue;
    if (std::find(binding.begin(), binding.end(), p.checks[j].name) == binding.end()) continue;
    json d = json::object();
    for (size_t i = 0; i < p.variables.size(); ++i)
      d[p.variables[i].v.name] = OptNum(s.values[j][i]);
    constraints[p.checks[j].name] = d;
  }
  return {{"objective", objective}, {"constraints", constraints}};
}

std::string GoalName(const Goal& g) {
  switch (g.kind) {
    case Goal::Kind::kMaximize:
      return "maximize";
    case Goal::Kind::kBoundary:
      return "boundary";
    case Goal::Kind::kReliability:
      return "reliability";
    default:
      return "minimize";
  }
}

search::SearchResult Search(const DesignProblem& p, const search::BatchEvaluator& evaluate,
                            const search::Options& o, int& n) {
  const auto vars = Variables(p);
  const auto& g = p.goal;
  if (g.kind == Goal::Kind::kBoundary || (vars.size() == 1 && g.variable >= 0)) {
    bool feasible_above = g.kind != Goal::Kind::kMaximize;
    if (g.kind == Goal::Kind::kBoundary) {
      // Which side is feasible: from the two bounds (memoised, so the search reuses them).
      auto lo = Start(p), hi = lo;
      lo[g.variable] = vars[g.variable].min;
      hi[g.variable] = vars[g.variable].max;
      const auto ends = evaluate({lo, hi});
      feasible_above = !(ends[0].feasible && !ends[1].feasible);
      if (ends[0].feasible == ends[1].feasible) {
        auto r = search::FindBoundary(evaluate, vars, Start(p), g.variable, true, o, n);
        r.converged = false;
        r.message = std::string("no flip between the bounds of ") + vars[g.variable].name +
                    (ends[0].feasible ? ": feasible at both" : ": infeasible at both") + "; " +
                    r.message;
        return r;
      }
    }
    return search::FindBoundary(evaluate, vars, Start(p), std::max(0, g.variable), feasible_above,
                                o, n);
  }
  return search::Optimize(evaluate, vars, o, n);
}

json ReliabilityResult(const DesignProblem& p, DesignEvaluator& ev,
                       const search::BatchEvaluator& evaluate, const search::Options& o) {
  int n = 0;
  const auto r = search::RunForm(evaluate, Variables(p), o, n);
  json importance = json::object();
  for (size_t i = 0; i < p.variables.size(); ++i)
    importance[p.variables[i].v.name] = Num(r.importance[i]);
  json out = {{"goal", "reliability"},
              {"method", "form_hlrf"},
              {"beta", Num(r.beta)},
              {"probability_of_failure", Num(r.probability_of_failure)},
              {"design_point", Named(p, r.x)},
              {"design_point_u", r.u},
              {"importance", importance},
              {"outputs", ev.KeyOutputs(r.x)},
              {"iterations", r.iterations},
              {"fd_step_u", search::kFormStepU},
              {"converged", r.converged},
              {"tolerance", {{"requested", p.tolerance}, {"reached", Num(r.residual)}}},
              {"message", r.message}};
  char line[256];
  std::snprintf(line, sizeof line, "FORM: beta %.6g, Pf %.4g, %d evaluations%s", r.beta,
                r.probability_of_failure, ev.points(), r.converged ? "" : " (not converged)");
  out["summary"] = line;
  return out;
}

}  // namespace

json RunDesignSearch(const DesignProblem& p, const RunContext& context) {
  DesignEvaluator ev(p, context);
  const search::BatchEvaluator evaluate = [&](const std::vector<std::vector<double>>& xs) {
    return ev(xs);
  };
  search::Options o;
  o.tolerance = p.tolerance;
  // The sensitivity's forward differences (one point per variable) come out of the same budget.
  const int reserve =
      p.goal.kind == Goal::Kind::kReliability ? 0 : static_cast<int>(p.variables.size());
  o.max_evaluations = std::max(2, p.max_evaluations - reserve);
  o.parallel = p.threads;
  json out;
  if (p.goal.kind == Goal::Kind::kReliability) {
    out = ReliabilityResult(p, ev, evaluate, o);
  } else {
    int n = 0;
    auto r = Search(p, evaluate, o, n);
    search::Sensitivity s;
    std::vector<search::Evaluation> nearby;
    if (r.found) {
      s = search::Sensitivities(evaluate, Variables(p), r.x, r.at, n);
      nearby = s.stepped;
    }
    if (r.other_side_at) nearby.push_back(*r.other_side_at);
    const json binding = Binding(p, r, nearby);
    out = {{"goal", GoalName(p.goal)},
           {"method", r.method},
           {p.goal.kind == Goal::Kind::kBoundary ? "boundary" : "optimum", Named(p, r.x)},
           {"feasible", r.at.feasible},
           {"objective",
            r.at.objective ? Num((p.goal.kind == Goal::Kind::kMaximize ? -1 : 1) * *r.at.objective)
                           : json(nullptr)},
           {"outputs", ev.KeyOutputs(r.x)},
           {"binding", binding},
           {"sensitivity", s.objective.empty() ? json(nullptr) : SensitivityJson(p, s, binding)},
           {"converged", r.converged},
           {"tolerance", {{"requested", p.tolerance}, {"reached", Num(r.tolerance_reached)}}},
           {"message", r.message}};
    if (!r.other_side.empty()) out["other_side"] = Named(p, r.other_side);
    std::string line = GoalName(p.goal) + " by " + r.method + ": ";
    for (size_t i = 0; i < p.variables.size(); ++i)
      line += (i ? ", " : "") + p.variables[i].v.name + " = " +
              VariableValue(p.variables[i].v, r.x[i]).dump();
    line += r.found ? "" : " (no feasible point: the least infeasible)";
    line += ", " + std::to_string(ev.points()) + " evaluations" +
            (r.converged ? "" : ", not converged");
    out["summary"] = line;
  }
  out["evaluations"] = ev.points();
  out["runs"] = ev.runs();
  out["memo_hits"] = ev.memo_hits();
  out["reused"] = ev.reused();
  out["trace"] = ev.Trace();
  return out;
}

}  // namespace cablessail::jobs::design
