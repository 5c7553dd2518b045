// POST /v1/jobs/{id}/predict: the outputs a succeeded estimator job's stored model predicts for
// the inputs in the body (jobs/kinds/predict.hpp). It reads the job as GET /v1/jobs/{id} does
// (the same visibility: another project's job is a 404), changes nothing, and answers 200 with
// {job, kind, columns, rows, outside_training_range, training_range}; 409 while the job has no
// result (as GET .../result), 422 for a kind that does not predict or inputs that do not fit.
#include "jobs/kinds/predict.hpp"
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"

namespace cablessail::api::handlers {

void PredictJob(Call& call) {
  using jobs::Code;
  using jobs::MakeProblem;
  const std::string& id = call.param(0);
  const auto job = call.service().Get(id, call.who);
  if (!job) return NotFoundJob(call, id);
  if (!jobs::IsEstimatorKind(job->kind)) {
    return SendProblem(
        call.res,
        MakeProblem(Code::kUnprocessable,
                    "job " + id + " is a " + job->kind + " job; only " + jobs::EstimatorKinds() +
                        " jobs predict",
                    {{"/kind", "is " + job->kind + ", not one of " + jobs::EstimatorKinds()}}));
  }
  if (job->state != jobs::JobState::kSucceeded) {
    const std::string state(jobs::StateName(job->state));
    const bool live = jobs::IsLive(job->state);
    jobs::Problem p = MakeProblem(
        Code::kConflict, "job " + id + " is " + state +
                             (live ? "; poll it until it has succeeded" : "; it has no model"));
    p.errors.push_back({"/state", "is " + state + ", not " +
                                      std::string(jobs::StateName(jobs::JobState::kSucceeded))});
    if (live) call.res.set_header("Retry-After", "1");
    return SendProblem(call.res, p);
  }
  engine::FieldErrors errors;
  if (!call.body.is_object()) {
    errors.push_back({"", "must be an object {\"inputs\": {\"columns\": [...], \"rows\": [...]}}"});
  } else {
    for (const auto& [key, value] : call.body.items()) {
      if (key != "inputs") errors.push_back({"/" + key, "is not a field (inputs)"});
    }
    if (!call.body.contains("inputs")) errors.push_back({"/inputs", "is required"});
  }
  if (!errors.empty()) {
    return SendProblem(
        call.res, MakeProblem(Code::kUnprocessable, "invalid predict request", std::move(errors)));
  }
  auto stored = call.service().ResultLocation(id, call.who);
  if (!stored) return SendProblem(call.res, MakeProblem(Code::kInternal, "result missing"));
  const json result = json::parse(call.service().ResultText(std::move(*stored)));
  auto answer = jobs::PredictFromResult(job->kind, result, call.body["inputs"]);
  if (auto* problem = std::get_if<jobs::Problem>(&answer)) return SendProblem(call.res, *problem);
  json& body = std::get<json>(answer);
  body["job"] = id;
  call.res.status = 200;
  call.res.set_content(body.dump(), kJson);
}

}  // namespace cablessail::api::handlers
