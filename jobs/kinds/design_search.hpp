// Kind design_search (issue 23): the passing boundary, the constrained optimum or the FORM
// reliability index over other kinds' specs. The spec is parsed into a DesignProblem
// (design_search_spec.cpp), points are evaluated through the registry by a DesignEvaluator
// (design_search_eval.cpp: patch, normalise, memoise by spec hash, run in parallel) and the
// numerics are engine/search. Shared here by those files only.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/search/search.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/core/thread_team.hpp"

namespace cablessail::jobs::design {

struct EvaluationDef {
  std::string name;
  const JobKind* kind = nullptr;
  json base;
};

struct VariableDef {
  engine::search::Variable v;
  std::vector<std::string> paths;  // per evaluation; "" = not set in that evaluation
  bool per_evaluation = false;     // given as paths {evaluation: pointer}
};

// One scalar check of one evaluation's result: a constraint expands into one per evaluation it
// applies to and per bound (min, max) it has.
struct Check {
  std::string name;  // e.g. "sc/required_tension_n <= 80"
  int evaluation = 0;
  std::string result;  // JSON pointer into that evaluation's result
  enum class Op { kEquals, kMin, kMax } op = Op::kEquals;
  json equals;
  double limit = 0.0;
};

struct Goal {
  enum class Kind { kMinimize, kMaximize, kBoundary, kReliability } kind = Kind::kMinimize;
  int variable = -1;   // the goal names a variable
  int evaluation = 0;  // else a result of this evaluation
  std::string result;
};

struct DesignProblem {
  std::vector<EvaluationDef> evaluations;
  std::vector<VariableDef> variables;
  std::vector<Check> checks;
  Goal goal;
  double tolerance = 1e-5;
  int max_evaluations = 500;
  int threads = 2;
};

// Parses a schema-valid spec with defaults; errors name the spec field. `normalize` also checks
// every variable path against each evaluated kind (a numeric field, kept by its normalisation)
// and replaces each base by its normalised form.
std::optional<DesignProblem> ParseDesignSpec(json& spec, engine::FieldErrors& errors,
                                             bool normalize);

// The value written at a variable's path for x (integers as integers).
json VariableValue(const engine::search::Variable& v, double x);

// Evaluates design points: each evaluation's base with the variables set, normalised by its kind,
// memoised by spec hash, taken from a stored job of the same hash when the runner has one
// (RunContext::stored_results), else distinct specs of a batch run in parallel on the job's
// threads. Records every distinct point for the trace. Throws engine::Cancelled when the job must
// stop.
class DesignEvaluator {
 public:
  DesignEvaluator(const DesignProblem& problem, const RunContext& context);
  std::vector<engine::search::Evaluation> operator()(const std::vector<std::vector<double>>& xs);

  int points() const { return static_cast<int>(trace_rows_.size()); }
  int runs() const { return runs_; }
  int memo_hits() const { return memo_hits_; }
  int reused() const { return reused_; }
  json Trace() const;
  // {evaluation: {column: value, summary, spec_hash}} at an evaluated point.
  json KeyOutputs(const std::vector<double>& x) const;

 private:
  struct Run {
    std::shared_ptr<const json> result;  // null when the run failed
    std::string reason;
    bool reused = false;  // taken from a stored job (RunContext::stored_results), not run
  };
  json PatchedSpec(int evaluation, const std::vector<double>& x, std::string& hash,
                   std::string& reason) const;
  engine::search::Evaluation Judge(const std::vector<double>& x,
                                   const std::vector<const Run*>& runs) const;
  void Record(const std::vector<double>& x, const std::vector<const Run*>& runs,
              const engine::search::Evaluation& e);

  const DesignProblem& problem_;
  const RunContext& context_;
  engine::mission::MissionMemo own_memo_;
  ThreadTeam team_;
  std::mutex progress_mutex_;
  std::map<std::string, Run> memo_;                                 // spec hash -> run
  std::vector<std::pair<int, std::string>> columns_;                // (evaluation, result pointer)
  std::map<std::vector<double>, std::vector<std::string>> hashes_;  // point -> spec hashes
  std::map<std::vector<double>, size_t> trace_index_;
  std::vector<json> trace_rows_;
  int runs_ = 0, memo_hits_ = 0, reused_ = 0;
};

// The result document of a search (design_search_result.cpp).
json RunDesignSearch(const DesignProblem& problem, const RunContext& context);

}  // namespace cablessail::jobs::design
