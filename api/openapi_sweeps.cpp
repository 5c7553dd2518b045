// The OpenAPI description of the sweep routes (api/http_api.cpp AddSweepRoutes, shapes from
// api/sweep_json.cpp and jobs/sweep/sweep.cpp) and the team routes (AddTeamRoutes). The bounds are
// the ones jobs/sweep/sweep.cpp enforces; tests/contract/test_openapi_routes.py checks that every
// route the router answers is here.
#include "api/job_json.hpp"
#include "api/openapi_parts.hpp"
#include "jobs/core/job_state.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::api::openapi {

namespace {

const json kPointer = {
    {"type", "string"}, {"pattern", "^/"}, {"description", "JSON pointer (RFC 6901)"}};

json Integer(int min, int max, const std::string& description) {
  return {{"type", "integer"}, {"minimum", min}, {"maximum", max}, {"description", description}};
}

json Nullable(const std::string& type, const std::string& description) {
  return {{"type", {type, "null"}}, {"description", description}};
}

void AddAxisSchemas(json& s) {
  const int max_points = jobs::kDefaultMaxSweepPoints;
  s["SweepRange"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"from", "to"}},
      {"description",
       "Values made from an interval, in the unit of the field the axis sets (grid/zip: "
       "`points` values from `from` to `to`, both included; sample: drawn uniformly, or "
       "uniformly in log, between them)"},
      {"properties",
       {{"from",
         {{"type", "number"},
          {"x-unit", "of the field at the axis' path"},
          {"description", "First end of the interval (from ≠ to; > 0 for log spacing)"}}},
        {"to",
         {{"type", "number"},
          {"x-unit", "of the field at the axis' path"},
          {"description", "Other end of the interval, included"}}},
        {"points",
         Integer(2, max_points,
                 "grid/zip: how many values the range makes (≥ 2; one value: use `values`); not "
                 "allowed in sample mode, where `samples` says how many points")},
        {"spacing",
         {{"enum", {"uniform", "chebyshev", "log"}},
          {"default", "uniform"},
          {"description",
           "uniform: equal steps; chebyshev: Chebyshev nodes of the interval (denser at the "
           "ends, ascending); log: equal ratios (from, to > 0). Sample mode: uniform or log"}}}}}};
  json axis_props = {
      {"path",
       {{"type", "string"},
        {"pattern", "^/"},
        {"description",
         "JSON pointer into the kind's spec naming the field this axis sets, e.g. /margin or "
         "/spacecraft/boom/length_m; must be a field of the kind's schema and must not overlap "
         "another axis' path"}}},
      {"values",
       {{"type", "array"},
        {"minItems", 1},
        {"maxItems", max_points},
        {"items", json::object()},
        {"description",
         "The values the field takes, each valid where the path points (grid/zip: in this "
         "order; sample: picked among them)"}}},
      {"range", Ref("SweepRange")},
      {"distribution", Ref("SweepDistribution")}};
  s["SweepAxisRequest"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"path"}},
      {"minProperties", 2},
      {"maxProperties", 2},
      {"description",
       "One axis: a spec field and its values, path and exactly one of values and range (sample "
       "mode: or distribution)"},
      {"properties", axis_props}};
  axis_props["values"]["description"] =
      "The axis' values in order (a grid/zip range expanded into them; absent for a sampled "
      "range)";
  s["SweepAxis"] = {{"type", "object"},
                    {"additionalProperties", false},
                    {"required", {"path"}},
                    {"description", "An axis as stored: the request's, a range with its values"},
                    {"properties", axis_props}};
}

// The request fields that are stored with the sweep and echoed in it.
json DefinitionProperties() {
  return {
      {"kind", Ref("KindName")},
      {"base",
       {{"type", "object"},
        {"description",
         "The spec every point starts from, as sent (each point sets its axis values into a copy "
         "and normalises it as POST /v1/jobs would; see the kind's spec schema)"}}},
      {"axes",
       {{"type", "array"},
        {"minItems", 1},
        {"maxItems", 16},
        {"items", Ref("SweepAxisRequest")},
        {"description", "1 to 16 axes; their paths must not overlap"}}},
      {"mode",
       {{"enum", {"grid", "zip", "sample"}},
        {"default", "grid"},
        {"description",
         "grid: Cartesian product of the axes, last axis fastest; zip: the i-th value of every "
         "axis (equal lengths); sample: `samples` points drawn over the axes"}}},
      {"samples", Integer(1, jobs::kDefaultMaxSweepPoints,
                          "sample mode only (required there): how many points to draw; "
                          "saltelli: base samples, each axes + 2 points, so samples × (axes + "
                          "2) must be within the limit")},
      {"seed",
       {{"type", "integer"},
        {"minimum", 0},
        {"default", 1},
        {"description",
         "sample mode only: seed of the platform-independent generator (mt19937_64), so a "
         "seed gives the same points everywhere"}}},
      {"sampling",
       {{"enum", {"latin_hypercube", "uniform_random", "sobol", "saltelli"}},
        {"default", "latin_hypercube"},
        {"description",
         "sample mode only: latin_hypercube (one point per stratum of every axis), "
         "uniform_random, sobol (Sobol' points with a seeded random digital shift; an extend "
         "continues the sequence) or saltelli (the A, B, AB_1..AB_d design of Saltelli 2010 for "
         "Sobol' indices: samples × (axes + 2) points)"}}},
      {"collect",
       {{"type", "object"},
        {"maxProperties", 64},
        {"propertyNames", {{"minLength", 1}, {"maxLength", 64}}},
        {"additionalProperties", kPointer},
        {"default", {{"summary", "/summary"}}},
        {"description",
         "Table columns: {column name: JSON pointer into each point's result}; columns in name "
         "order; a pointer missing in a result gives null"}}},
      {"name",
       {{"type", "string"},
        {"minLength", 1},
        {"maxLength", 200},
        {"description", "Free label shown with the sweep"}}},
      {"tags", Ref("Tags")},
      {"max_parallel",
       Integer(1, 100000, "At most this many points run at once (default: every worker)")},
      {"reuse",
       {{"enum", {"if_succeeded", "never"}},
        {"default", "if_succeeded"},
        {"description",
         "if_succeeded: a point whose spec_hash and engine version match a succeeded job of "
         "the project links to that job's result instead of running again; never: recompute"}}}};
}

json SweepCounts() {
  json props = json::object();
  for (const auto state : jobs::kJobStates) {
    const std::string name(jobs::StateName(state));
    props[name] = {
        {"type", "integer"}, {"minimum", 0}, {"description", "Points (child jobs) now " + name}};
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"required", StateNamesJson()},
          {"description", "Points by state"},
          {"properties", props}};
}

json SweepLinks() {
  const std::vector<std::pair<std::string, std::string>> links = {
      {"self", "This sweep"},
      {"table", "Its table as JSON {columns, rows}"},
      {"table_csv", "Its table as CSV"},
      {"jobs", "Its points as jobs (GET /v1/jobs?sweep=)"},
      {"cancel", "POST here to cancel the points not yet finished"},
      {"retry", "POST here to queue failed and cancelled points again"},
      {"extend", "POST {axes} or {samples} here to add points"}};
  json props = json::object(), required = json::array();
  for (const auto& [name, description] : links) {
    props[name] = Str(description);
    required.push_back(name);
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"required", required},
          {"description", "Where to read and change the sweep"},
          {"properties", props}};
}

json SweepSchema() {
  json props = DefinitionProperties();
  props["axes"]["items"] = Ref("SweepAxis");
  props["name"] = Nullable("string", "Free label from the request; null if none");
  props["collect"].erase("default");
  props["max_parallel"] = {{"type", {"integer", "null"}},
                           {"minimum", 1},
                           {"description", "Cap on points running at once; null: none"}};
  props["samples"]["description"] = "sample mode only: points drawn so far (all batches)";
  props["id"] = Str("Sweep id (opaque; s...)");
  props["state"] = {
      {"$ref", "#/components/schemas/JobState"},
      {"description",
       "Follows the points: queued (none started), running, succeeded (all), failed (some "
       "failed or were cancelled), cancelled (cancel asked, nothing left)"}};
  props["points"] = {{"type", "integer"}, {"minimum", 0}, {"description", "Points in all"}};
  props["counts"] = SweepCounts();
  props["reused"] = {{"type", "integer"},
                     {"minimum", 0},
                     {"description", "Points linked to an earlier job's result (reuse)"}};
  props["progress"] = {{"type", "number"},
                       {"minimum", 0},
                       {"maximum", 1},
                       {"x-unit", "1"},
                       {"description",
                        "Fraction done: finished points plus the progress of running ones, over "
                        "all points (dimensionless)"}};
  props["eta_s"] = {{"type", {"number", "null"}},
                    {"minimum", 0},
                    {"x-unit", "s"},
                    {"description",
                     "Seconds to go: points left × mean_child_s / points running at once; 0 when "
                     "nothing is left, null before a point has finished"}};
  props["mean_child_s"] = {
      {"type", {"number", "null"}},
      {"exclusiveMinimum", 0},
      {"x-unit", "s"},
      {"description", "Mean run time of the finished points, seconds; null before one"}};
  props["created_at"] = {
      {"type", "string"}, {"format", "date-time"}, {"description", "RFC 3339 UTC"}};
  props["finished_at"] = {{"type", {"string", "null"}},
                          {"format", "date-time"},
                          {"description", "When the last point finished; null while any is live"}};
  props["cancel_requested"] = {{"type", "boolean"}, {"description", "A cancel was asked for"}};
  props["project"] =
      Str("The project the sweep and its points belong to (its submitter's token's)");
  props["created_by"] = Str("The user whose token submitted it (local without auth)");
  props["links"] = SweepLinks();
  json required = json::array();
  for (const auto& [key, value] : props.items()) {
    (void)value;
    if (key != "samples" && key != "seed" && key != "sampling") required.push_back(key);
  }
  return {{"type", "object"},
          {"additionalProperties", false},
          {"required", required},
          {"description", "A sweep: its definition, its points' counts, progress and links"},
          {"properties", props}};
}

}  // namespace

void AddSweepSchemas(json& s) {
  AddAxisSchemas(s);
  AddStatisticsSchemas(s);
  s["SweepRequest"] = {{"type", "object"},
                       {"additionalProperties", false},
                       {"required", {"kind", "base", "axes"}},
                       {"description", "A kind run over a set of points, one table back"},
                       {"properties", DefinitionProperties()}};
  s["SweepExtend"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"description",
       "More points: {axes} appends values to axes (grid: the new combinations only; zip: "
       "every axis, equal counts), {samples} draws more in sample mode; existing points are "
       "not rerun"},
      {"properties",
       {{"axes",
         {{"type", "array"},
          {"minItems", 1},
          {"items", Ref("SweepAxisRequest")},
          {"description", "Axes of the sweep (by path) with the values to add"}}},
        {"samples",
         Integer(1, jobs::kDefaultMaxSweepPoints, "sample mode: how many points to add")}}}};
  s["Sweep"] = SweepSchema();
  s["SweepList"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"items", "next_cursor"}},
      {"properties",
       {{"items", {{"type", "array"}, {"items", Ref("Sweep")}, {"description", "Newest first"}}},
        {"next_cursor",
         Nullable("string", "Pass as ?cursor= for the next page; null on the last")}}}};
  s["SweepTable"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"columns", "rows"}},
      {"description", "One row per point, in index order; partial while the sweep runs"},
      {"properties",
       {{"columns",
         {{"type", "array"},
          {"items", {{"type", "string"}}},
          {"description",
           "index, the axis paths, the collected columns (name order), state, reason, job_id"}}},
        {"rows",
         {{"type", "array"},
          {"items", {{"type", "array"}, {"items", json::object()}}},
          {"description",
           "Per point, one value per column: its index, its axis values, the collected values "
           "(null where the pointer is absent or the point has no result), its state, the "
           "failure reason (null unless failed), its job id"}}}}}};
}

void AddSweepPaths(json& paths) {
  const json id = IdParam("Sweep id");
  const json not_found = ProblemResponse("No such sweep (or another project's)");
  const json body_problems = {
      {"400", ProblemResponse("Malformed JSON")},
      {"413", ProblemResponse("Body larger than --max-body-bytes")},
      {"415", ProblemResponse("Not JSON")},
      {"422", ProblemResponse("Validation failed: errors[] names each field; a bad point names "
                              "the point and the axis value or base field, and nothing is "
                              "queued; a point over the per-job work budget, or points adding up "
                              "to more than --max-sweep-work per-job budgets (at /axes)")},
      {"429", ProblemResponse("The project would have more than --max-queued-children sweep "
                              "children queued, or this token submits sweeps faster than "
                              "--sweep-submit-rate-per-s; Retry-After says when to try again")}};
  json submit = Operation(
      "submitSweep", "Submit a sweep: every point validated and queued as a job",
      {{"202", JsonResponse("Accepted; Location names the sweep", Ref("Sweep"))},
       {"200",
        JsonResponse("Idempotent replay: the sweep first created with this key", Ref("Sweep"))}},
      {IdempotencyKeyParam("sweep")});
  submit["responses"].update(body_problems);
  submit["requestBody"] = {{"required", true}, {"content", JsonContent(Ref("SweepRequest"))}};
  paths["/v1/sweeps"]["post"] = submit;
  paths["/v1/sweeps"]["get"] = Operation(
      "listSweeps", "List sweeps, newest first",
      {{"200", JsonResponse("A page of sweeps", Ref("SweepList"))},
       {"422", ProblemResponse("Invalid query parameter; errors[] names it as /query/<name>")}},
      {Param("state", "query", Ref("JobState"), "Only sweeps in this (derived) state", false),
       Param("kind", "query", Ref("KindName"), "Only sweeps of this kind", false),
       Param("tag", "query", {{"type", "string"}}, "Only sweeps carrying this tag", false),
       Param("limit", "query",
             {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}, {"default", 50}},
             "Page size (sweeps per page)", false),
       Param("cursor", "query", {{"type", "string"}}, "next_cursor of the previous page", false)});
  paths["/v1/sweeps/{id}"]["get"] = Operation(
      "getSweep", "Get a sweep (weak ETag; If-None-Match gives 304; Retry-After while live)",
      {{"200", JsonResponse("The sweep", Ref("Sweep"))},
       {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
       {"404", not_found}},
      {id, IfNoneMatchParam()});
  paths["/v1/sweeps/{id}/table"]["get"] =
      Operation("getSweepTable", "The sweep's table (CSV with Accept: text/csv)",
                {{"200",
                  {{"description", "One row per point"},
                   {"content",
                    {{"application/json", {{"schema", Ref("SweepTable")}}},
                     {"text/csv", {{"schema", {{"type", "string"}}}}}}}}},
                 {"404", not_found}},
                {id});
  paths["/v1/sweeps/{id}/table.csv"]["get"] =
      Operation("getSweepTableCsv", "The sweep's table as RFC 4180 CSV with a header line",
                {{"200",
                  {{"description", "One line per point (Content-Disposition: attachment)"},
                   {"content", {{"text/csv", {{"schema", {{"type", "string"}}}}}}}}},
                 {"404", not_found}},
                {id});
  const json changed = JsonResponse("Done; the sweep as it is now", Ref("Sweep"));
  const json not_owner = ProblemResponse("A writer may change only its own sweeps");
  paths["/v1/sweeps/{id}/cancel"]["post"] = Operation(
      "cancelSweep", "Cancel a sweep (no request body): queued points now, running within 1 s",
      {{"202", changed}, {"403", not_owner}, {"404", not_found}}, {id});
  paths["/v1/sweeps/{id}/retry"]["post"] =
      Operation("retrySweep", "Queue the failed and cancelled points again (no request body)",
                {{"202", changed}, {"403", not_owner}, {"404", not_found}}, {id});
  json extend = Operation(
      "extendSweep", "Add points to a sweep",
      {{"202", changed},
       {"403", not_owner},
       {"404", not_found},
       {"409", ProblemResponse("The sweep was extended meanwhile (read it and retry), or this "
                               "server no longer has its kind")}},
      {id});
  extend["responses"].update(body_problems);
  extend["requestBody"] = {{"required", true}, {"content", JsonContent(Ref("SweepExtend"))}};
  paths["/v1/sweeps/{id}/extend"]["post"] = extend;
  AddStatisticsPaths(paths);
}

void AddTeamSchemas(json& s) {
  const json nullable_text = {{"type", {"string", "null"}}, {"minLength", 1}};
  json name = nullable_text, note = nullable_text;
  name["maxLength"] = 200;
  name["description"] = "New label; null removes it";
  note["maxLength"] = 4000;
  note["description"] = "Free text about the run; null removes it";
  s["JobPatch"] = {{"type", "object"},
                   {"additionalProperties", false},
                   {"minProperties", 1},
                   {"description", "The editable fields of a job; spec, kind and result are not"},
                   {"properties", {{"name", name}, {"note", note}, {"tags", Ref("Tags")}}}};
  const json values = {{"type", "array"},
                       {"items", json::object()},
                       {"description", "One per compared job, in ?ids= order; null where absent"}};
  s["Comparison"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required",
       {"ids", "kinds", "spec_hashes", "same_spec_hash", "spec_differences", "key_results"}},
      {"description", "Two to ten jobs side by side"},
      {"properties",
       {{"ids", {{"type", "array"}, {"items", {{"type", "string"}}}, {"description", "The jobs"}}},
        {"kinds", {{"type", "array"}, {"items", Ref("KindName")}, {"description", "Their kinds"}}},
        {"spec_hashes",
         {{"type", "array"}, {"items", {{"type", "string"}}}, {"description", "Their spec_hash"}}},
        {"same_spec_hash", {{"type", "boolean"}, {"description", "All ran the same computation"}}},
        {"spec_differences",
         {{"type", "array"},
          {"description", "The normalised spec fields whose values differ"},
          {"items",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"pointer", "values"}},
            {"properties",
             {{"pointer", Str("JSON pointer of the field, under /spec")}, {"values", values}}}}}}},
        {"key_results",
         {{"type", "array"},
          {"description",
           "The kind's key numbers (mission_check: required tension, stroke, deflection, twist, "
           "thrust loss, binding case, outcome; others: the result's top-level scalars)"},
          {"items",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"pointer", "values"}},
            {"properties",
             {{"pointer", Str("JSON pointer of the number, under /result")},
              {"values", values}}}}}}}}}};
  s["AuditList"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"items"}},
      {"properties",
       {{"items",
         {{"type", "array"},
          {"description", "Newest first"},
          {"items",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"seq", "at", "actor", "project", "action", "target", "detail"}},
            {"properties",
             {{"seq",
               {{"type", "integer"},
                {"description", "Position in the log; pass as ?before= for older entries"}}},
              {"at", {{"type", "string"}, {"description", "When, RFC 3339 UTC"}}},
              {"actor", Str("The user who acted")},
              {"project", Str("The project acted in (empty for server-wide actions)")},
              {"action", Str("What was done, e.g. job.submit, token.create")},
              {"target", Str("The job, sweep or token acted on")},
              {"detail", Str("More about it (may be empty)")}}}}}}}}}};
  s["WhoAmI"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"user", "project", "role", "token_id"}},
      {"description", "The caller as the server sees it"},
      {"properties",
       {{"user", Str("User name (local without auth)")},
        {"project", Nullable("string", "The token's project; null for a server-wide token")},
        {"role", {{"enum", {"reader", "writer", "admin"}}, {"description", "The token's role"}}},
        {"token_id", Nullable("string", "The token's id; null without auth")}}}};
}

void AddTeamPaths(json& paths) {
  const json id = IdParam("Job id");
  json patch = Operation(
      "updateJob", "Edit a job's name, tags or note (If-Match for optimistic concurrency)",
      {{"200", JsonResponse("The job as edited", Ref("Job"))},
       {"400", ProblemResponse("Malformed JSON, or an empty If-Match")},
       {"403", ProblemResponse("A writer may edit only its own jobs")},
       {"404", ProblemResponse("No such job")},
       {"412", ProblemResponse("The job changed since the ETag in If-Match")},
       {"415", ProblemResponse("Not JSON")},
       {"422", ProblemResponse("A field is not editable or breaks its rule")}},
      {id, Param("If-Match", "header", {{"type", "string"}, {"minLength", 1}},
                 "The job's ETag from a GET: edit only if it has not changed since (* : any "
                 "version; empty: 400)",
                 false)});
  patch["requestBody"] = {{"required", true}, {"content", JsonContent(Ref("JobPatch"))}};
  paths["/v1/jobs/{id}"]["patch"] = patch;
  paths["/v1/jobs/{id}/request"]["get"] = Operation(
      "getJobRequest", "The request that reproduces the job (POST /v1/jobs, cablessail run)",
      {{"200", JsonResponse("{kind, spec, name?, tags?}", Ref("JobRequest"))},
       {"404", ProblemResponse("No such job")}},
      {id});
  paths["/v1/compare"]["get"] = Operation(
      "compareJobs", "Compare jobs: the spec fields that differ and the key results",
      {{"200", JsonResponse("The comparison", Ref("Comparison"))},
       {"404", ProblemResponse("One of the jobs does not exist")},
       {"422", ProblemResponse("ids is not 2 to 10 job ids, or another parameter was sent")}},
      {Param(
          "ids", "query",
          {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.-]{1,64}(,[A-Za-z0-9_.-]{1,64}){1,9}$"}},
          "2 to 10 job ids separated by commas", true)});
  paths["/v1/audit"]["get"] = Operation(
      "listAudit", "The audit log of the admin's scope, newest first (admin role)",
      {{"200", JsonResponse("Entries", Ref("AuditList"))},
       {"422", ProblemResponse("limit is not an integer from 1 to 1000")}},
      {Param("limit", "query",
             {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}, {"default", 100}},
             "Entries per page", false),
       Param("before", "query", {{"type", "integer"}},
             "Only entries older than this seq (the last seq of the previous page)", false)});
  paths["/v1/whoami"]["get"] = Operation("whoAmI", "Who the caller's token says it is",
                                         {{"200", JsonResponse("The caller", Ref("WhoAmI"))}});
}

}  // namespace cablessail::api::openapi
