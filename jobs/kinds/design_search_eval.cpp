// design_search: a design point -> each evaluation's spec (base with the variables set) ->
// normalised by its kind -> memoised by spec hash -> run through the kind registry, the distinct
// specs of one batch in parallel on the job's threads -> judged against the checks.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>

#include "jobs/core/canonical.hpp"
#include "jobs/kinds/design_search.hpp"

namespace cablessail::jobs::design {
namespace {

namespace search = engine::search;

// The value at `pointer` of a result, or null.
json ValueAt(const json* result, const std::string& pointer) {
  if (result == nullptr) return nullptr;
  try {
    const json::json_pointer p(pointer);
    return result->contains(p) ? (*result)[p] : json(nullptr);
  } catch (const json::exception&) {
    return nullptr;  // a pointer through a value of another shape: missing
  }
}

std::string ColumnName(const DesignProblem& p, int evaluation, const std::string& pointer) {
  return p.evaluations[evaluation].name + pointer;
}

}  // namespace

DesignEvaluator::DesignEvaluator(const DesignProblem& problem, const RunContext& context)
    : problem_(problem), context_(context), team_(problem.threads) {
  auto add = [&](int e, const std::string& pointer) {
    const auto key = std::make_pair(e, pointer);
    if (std::find(columns_.begin(), columns_.end(), key) == columns_.end()) columns_.push_back(key);
  };
  for (const auto& c : problem.checks) add(c.evaluation, c.result);
  if (problem.goal.variable < 0 && !problem.goal.result.empty())
    add(problem.goal.evaluation, problem.goal.result);
}

json DesignEvaluator::PatchedSpec(int e, const std::vector<double>& x, std::string& hash,
                                  std::string& reason) const {
  const auto& def = problem_.evaluations[e];
  json spec = def.base;
  for (size_t i = 0; i < problem_.variables.size(); ++i) {
    const std::string& path = problem_.variables[i].paths[e];
    if (!path.empty())
      spec[json::json_pointer(path)] = VariableValue(problem_.variables[i].v, x[i]);
  }
  engine::FieldErrors errors;
  auto normalized = def.kind->Normalize(CanonicalValue(spec), errors);
  if (!normalized) {
    // A point the kind refuses (outside its own limits) is infeasible, not an error.
    reason = errors.empty() ? "invalid" : errors[0].path + " " + errors[0].message;
    hash = "invalid:" + SpecHash(def.kind->name(), spec);
    return nullptr;
  }
  hash = SpecHash(def.kind->name(), *normalized);
  return *normalized;
}

std::vector<search::Evaluation> DesignEvaluator::operator()(
    const std::vector<std::vector<double>>& xs) {
  const size_t ne = problem_.evaluations.size();
  // Distinct specs not yet memoised, in the order first met.
  struct Task {
    int evaluation;
    json spec;
    std::string hash, reason;
  };
  std::vector<Task> tasks;
  std::vector<std::vector<std::string>> hashes(xs.size(), std::vector<std::string>(ne));
  std::set<std::string> queued;
  for (size_t i = 0; i < xs.size(); ++i) {
    for (size_t e = 0; e < ne; ++e) {
      Task t{static_cast<int>(e), nullptr, "", ""};
      t.spec = PatchedSpec(static_cast<int>(e), xs[i], t.hash, t.reason);
      hashes[i][e] = t.hash;
      if (memo_.count(t.hash) || queued.count(t.hash)) {
        ++memo_hits_;
        continue;
      }
      queued.insert(t.hash);
      tasks.push_back(std::move(t));
    }
  }
  std::vector<Run> done(tasks.size());
  std::atomic<bool> cancelled{false};
  const double fraction =
      std::min(0.99, static_cast<double>(points() + static_cast<int>(xs.size())) /
                         std::max(1, problem_.max_evaluations));
  team_.For(static_cast<int>(tasks.size()), [&](int k) {
    Task& t = tasks[k];
    if (t.spec.is_null() || cancelled) {
      done[k].reason = t.reason;
      return;
    }
    // A stored succeeded job of this spec (same hash, engine version, project) is its answer.
    if (context_.stored_results != nullptr) {
      if (auto stored = context_.stored_results->Find(t.hash)) {
        done[k].result = std::make_shared<const json>(std::move(*stored));
        done[k].reused = true;
        return;
      }
    }
    RunContext child;
    child.mission_memo = context_.mission_memo != nullptr ? context_.mission_memo : &own_memo_;
    child.progress = [&](double) {
      std::lock_guard lock(progress_mutex_);
      if (!cancelled && !context_.progress(fraction)) cancelled = true;
      return !cancelled;
    };
    const RunOutcome outcome = problem_.evaluations[t.evaluation].kind->Run(t.spec, child);
    if (outcome.cancelled) cancelled = true;
    if (outcome.result) {
      done[k].result = std::make_shared<const json>(*outcome.result);
    } else {
      done[k].reason = outcome.error.reason + ": " + outcome.error.detail;
    }
  });
  if (cancelled) throw engine::Cancelled{};
  for (size_t k = 0; k < tasks.size(); ++k) {
    if (!tasks[k].spec.is_null()) ++(done[k].reused ? reused_ : runs_);
    memo_[tasks[k].hash] = std::move(done[k]);
  }
  std::vector<search::Evaluation> out;
  for (size_t i = 0; i < xs.size(); ++i) {
    std::vector<const Run*> runs;
    for (size_t e = 0; e < ne; ++e) runs.push_back(&memo_.at(hashes[i][e]));
    out.push_back(Judge(xs[i], runs));
    hashes_[xs[i]] = hashes[i];
    Record(xs[i], runs, out.back());
  }
  {
    std::lock_guard lock(progress_mutex_);
    const double f =
        std::min(0.99, static_cast<double>(points()) / std::max(1, problem_.max_evaluations));
    if (!context_.progress(f)) throw engine::Cancelled{};
  }
  context_.report("searching", {{"evaluations", points()}, {"runs", runs_}, {"reused", reused_}});
  return out;
}

search::Evaluation DesignEvaluator::Judge(const std::vector<double>& x,
                                          const std::vector<const Run*>& runs) const {
  search::Evaluation e;
  e.feasible = true;
  for (const auto& c : problem_.checks) {
    const json v = ValueAt(runs[c.evaluation]->result.get(), c.result);
    std::optional<double> margin, value;
    bool holds = false;
    if (c.op == Check::Op::kEquals) {
      holds = v == c.equals;
    } else if (v.is_number()) {
      value = v.get<double>();
      const double scale = c.limit != 0 ? std::abs(c.limit) : 1.0;
      margin = (c.op == Check::Op::kMax ? c.limit - *value : *value - c.limit) / scale;
      holds = *margin >= 0;
    }
    e.margins.push_back(margin);
    e.values.push_back(value);
    e.holds.push_back(holds);
    e.feasible = e.feasible && holds;
  }
  const auto& g = problem_.goal;
  const double sign = g.kind == Goal::Kind::kMaximize ? -1.0 : 1.0;
  if (g.variable >= 0) {
    e.objective = sign * x[g.variable];
  } else if (!g.result.empty()) {
    const json v = ValueAt(runs[g.evaluation]->result.get(), g.result);
    if (v.is_number()) e.objective = sign * v.get<double>();
  }
  return e;
}

void DesignEvaluator::Record(const std::vector<double>& x, const std::vector<const Run*>& runs,
                             const search::Evaluation& e) {
  if (trace_index_.count(x)) return;
  json row = json::array({static_cast<int>(trace_rows_.size())});
  for (size_t i = 0; i < x.size(); ++i) row.push_back(VariableValue(problem_.variables[i].v, x[i]));
  for (const auto& [ev, pointer] : columns_)
    row.push_back(ValueAt(runs[ev]->result.get(), pointer));
  row.push_back(e.feasible);
  trace_index_[x] = trace_rows_.size();
  trace_rows_.push_back(std::move(row));
}

json DesignEvaluator::Trace() const {
  json columns = json::array({"evaluation"});
  for (const auto& v : problem_.variables) columns.push_back(v.v.name);
  for (const auto& [ev, pointer] : columns_) columns.push_back(ColumnName(problem_, ev, pointer));
  columns.push_back("feasible");
  return {{"columns", columns}, {"rows", trace_rows_}};
}

json DesignEvaluator::KeyOutputs(const std::vector<double>& x) const {
  json out = json::object();
  const auto it = hashes_.find(x);
  if (it == hashes_.end()) return out;
  for (size_t e = 0; e < problem_.evaluations.size(); ++e) {
    const Run& run = memo_.at(it->second[e]);
    const json* r = run.result.get();
    json item = json::object();
    for (const auto& [ev, pointer] : columns_) {
      if (ev == static_cast<int>(e)) item[pointer] = ValueAt(r, pointer);
    }
    item["summary"] = r != nullptr ? ValueAt(r, "/summary") : json(run.reason);
    item["spec_hash"] = r != nullptr ? ValueAt(r, "/spec_hash") : json(nullptr);
    out[problem_.evaluations[e].name] = item;
  }
  return out;
}

}  // namespace cablessail::jobs::design
