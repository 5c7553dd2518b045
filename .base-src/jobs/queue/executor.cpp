#include "jobs/queue/executor.hpp"

namespace cablessail::jobs {

std::variant<std::string, Problem> ChooseExecutor(const json& body, const std::string& kind,
                                                  int points, const ExecutorRouting& routing) {
  if (body.is_object() && body.contains("executor")) {
    const json& e = body["executor"];
    if (!e.is_string() || (e != "local" && e != "slurm")) {
      Problem p = MakeProblem(Code::kUnprocessable, "1 field(s) failed validation; see errors",
                              {{"/executor", "must be \"local\" or \"slurm\""}});
      p.reason = "invalid_spec";
      return p;
    }
    if (e == "slurm" && !routing.slurm_configured) {
      Problem p = MakeProblem(Code::kUnprocessable, "1 field(s) failed validation; see errors",
                              {{"/executor",
                                "\"slurm\" is not configured on this server (serve --executor "
                                "slurm --slurm-partition P --slurm-shared-dir DIR)"}});
      p.reason = "invalid_spec";
      return p;
    }
    return e.get<std::string>();
  }
  if (!routing.slurm_configured) return std::string("local");
  if (routing.kinds.count(kind) || (points > 0 && points >= routing.min_sweep_points))
    return std::string("slurm");
  return std::string("local");
}

}  // namespace cablessail::jobs

namespace cablessail::jobs {

const json& WithoutExecutor(const json& body, json& scratch) {
  if (!body.is_object() || !body.contains("executor")) return body;
  scratch = body;
  scratch.erase("executor");
  return scratch;
}

}  // namespace cablessail::jobs
