// OpenAPI 3.1 document built from the same schemas the server validates with. Each kind's schema
// carries its definitions bundled in $defs (so /v1/kinds/{kind} serves self-contained schemas);
// here they are hoisted into components.schemas once, shared definitions (schemas/common.json)
// under one name, so generated clients get one type per definition.
#include <stdexcept>

#include "api/http_api.hpp"
#include "api/job_json.hpp"
#include "api/openapi_parts.hpp"
#include "jobs/core/kind.hpp"

namespace cablessail::api {

using jobs::json;
using namespace openapi;  // the document's building blocks (api/openapi_parts.hpp)

namespace {

// Real requests and responses captured from a server (schemas/examples/, made by
// tools/contract/capture_examples.py), compiled in with the schemas; null when absent.
json Example(const std::string& file) {
  const auto& files = jobs::EmbeddedSchemas();
  const auto it = files.find("examples/" + file + ".json");
  return it == files.end() ? json(nullptr) : json::parse(it->second);
}

// Component name of a bundled definition: "common.boom" stays (shared by every kind); a kind's
// own "options" becomes "boom_statics_spec.options".
std::string ComponentName(const std::string& owner, const std::string& def) {
  return def.find('.') != std::string::npos ? def : owner + "." + def;
}

json RewriteRefs(json node, const std::string& owner) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (it.key() == "$ref" && it.value().is_string()) {
        const std::string ref = it.value();
        if (ref.rfind("#/$defs/", 0) == 0)
          it.value() = "#/components/schemas/" + ComponentName(owner, ref.substr(8));
      } else {
        it.value() = RewriteRefs(it.value(), owner);
      }
    }
  } else if (node.is_array()) {
    for (auto& v : node) v = RewriteRefs(v, owner);
  }
  return node;
}

// Puts `schema` under components as `owner` and its $defs beside it. A definition already there
// (a common one, from another kind) must be identical: the document has one meaning per name.
void Hoist(json schema, const std::string& owner, json& components) {
  if (schema.contains("$defs")) {
    for (const auto& [def, body] : schema["$defs"].items()) {
      const std::string name = ComponentName(owner, def);
      json rewritten = RewriteRefs(body, owner);
      if (components.contains(name) && components[name] != rewritten)
        throw std::logic_error("OpenAPI: two different definitions named " + name);
      components[name] = std::move(rewritten);
    }
    schema.erase("$defs");
  }
  schema.erase("$schema");
  schema.erase("$id");
  components[owner] = RewriteRefs(std::move(schema), owner);
}

// The envelope documents: field errors, problems, states, kind names, tags.
void AddEnvelopeSchemas(json& s, const std::vector<std::string>& kind_names) {
  s["FieldError"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"path", "message"}},
      {"properties",
       {{"path", Str("JSON pointer (RFC 6901) into the request, e.g. /spec/boom/length_m")},
        {"message", Str("The rule the value broke")}}}};
  s["Problem"] = {
      {"type", "object"},
      {"description", "RFC 9457 problem details"},
      {"required", {"type", "title", "status", "detail", "errors"}},
      {"properties",
       {{"type", Str("URN naming the problem type, e.g. urn:cablessail:problem:validation-error")},
        {"title", Str("Short summary of the problem type")},
        {"status",
         {{"type", "integer"},
          {"minimum", 400},
          {"maximum", 599},
          {"description", "HTTP status code"}}},
        {"detail", Str("What went wrong in this occurrence")},
        {"reason",
         {{"enum",
           {"invalid_spec", "error", "timeout", "worker_lost", "did_not_converge", "cancelled",
            "result_too_large"}},
          {"description", "For job errors: why the job failed"}}},
        {"errors",
         {{"type", "array"},
          {"items", Ref("FieldError")},
          {"description", "One entry per field that broke a rule (empty if none)"}}}}}};
  s["JobState"] = {{"enum", StateNamesJson()},
                   {"description", "queued → running → succeeded | failed | cancelled"}};
  s["KindName"] = {{"enum", kind_names}, {"description", "A job kind (GET /v1/kinds)"}};
  s["Tags"] = {{"type", "array"},
               {"maxItems", 32},
               {"description", "Labels to filter listings by (GET /v1/jobs?tag=)"},
               {"items", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.:=-]{1,64}$"}}}};
}

// The job resource's properties about its run: progress, ETA, sweep membership, where it runs,
// phase and live numbers.
json JobRunProperties() {
  return {{"progress",
           {{"type", "number"},
            {"minimum", 0},
            {"maximum", 1},
            {"x-unit", "1"},
            {"description", "Fraction of the work done, 0–1 (dimensionless)"}}},
          {"eta_s",
           {{"type", {"number", "null"}},
            {"minimum", 0},
            {"x-unit", "s"},
            {"description",
             "Seconds left while running, from the rate measured so far "
             "(elapsed time / progress); null otherwise"}}},
          {"sweep_id",
           {{"type", {"string", "null"}},
            {"description", "The sweep this job is a point of; null otherwise"}}},
          {"sweep_index",
           {{"type", {"integer", "null"}},
            {"minimum", 0},
            {"description", "Index of the point in its sweep; null otherwise"}}},
          {"reused_from",
           {{"type", {"string", "null"}},
            {"description",
             "The succeeded job whose result this one links to "
             "(same spec_hash and engine); null otherwise"}}},
          {"executor",
           {{"type", "string"},
            {"enum", {"local", "slurm"}},
            {"description",
             "Where it runs: local (the server's workers) or slurm (a Slurm batch job or array "
             "task); chosen by the server's routing or the request's \"executor\""}}},
          {"slurm_job_id",
           {{"type", {"string", "null"}},
            {"description",
             "The Slurm job that runs it: \"<array job>_<task>\" for a sweep child, \"<job>\" "
             "for a single job; null until submitted and for local jobs"}}},
          {"phase",
           {{"type", {"string", "null"}},
            {"description",
             "What the job is doing: queued, or the phase its kind last reported "
             "(nn_fk: data_set, validation_data_set, training; tension_sweep: "
             "sweep), done once it succeeded (a failed or cancelled job keeps the "
             "phase it ended in); null if the kind reports none"}}},
          {"live",
           {{"type", {"object", "null"}},
            {"description",
             "The kind's last live numbers, kept after the job ends "
             "(nn_fk training: epoch, epochs, training_loss and validation_loss, "
             "standardised half-MSE of Eq 3.17, dimensionless, and curve, the "
             "{columns, rows} training curve so far, at most 200 evenly spaced "
             "epochs with the first and the latest; tension_sweep: "
             "points_done of points, model, cable_radius_m in m); null if none"}}}};
}

// The job resource's properties about what it is: spec, provenance, times, error, labels, links.
json JobRecordProperties(const std::vector<std::string>& kind_names) {
  const json nullable_time = {{"type", {"string", "null"}},
                              {"format", "date-time"},
                              {"description", "RFC 3339 UTC; null until it happens"}};
  json spec_refs = json::array();
  for (const auto& k : kind_names) spec_refs.push_back(Ref(k + "_spec"));
  return {
      {"spec",
       {{"anyOf", spec_refs},
        {"description",
         "The normalised spec: defaults filled in, presets expanded; "
         "the schema is the one of `kind` (absent in lists with view=summary)"}}},
      {"spec_hash",
       {{"type", "string"},
        {"pattern", "^[0-9a-f]{64}$"},
        {"description", "sha256 of kind + canonical spec"}}},
      {"engine_version", Str("Version of the engine that accepted the job")},
      {"created_at",
       {{"type", "string"}, {"format", "date-time"}, {"description", "RFC 3339 UTC"}}},
      {"started_at", nullable_time},
      {"finished_at", nullable_time},
      {"attempt",
       {{"type", "integer"},
        {"minimum", 0},
        {"description", "Runs started so far (a lost worker's job runs again)"}}},
      {"cancel_requested", {{"type", "boolean"}, {"description", "A cancel was asked for"}}},
      {"error",
       {{"oneOf", {Ref("Problem"), {{"type", "null"}}}},
        {"description", "Why the job failed or was cancelled; null otherwise"}}},
      {"name", {{"type", {"string", "null"}}, {"description", "Free label from the request"}}},
      {"tags", Ref("Tags")},
      {"project", Str("The project the job belongs to (its submitter's token's project)")},
      {"created_by", Str("The user whose token submitted it (local without auth)")},
      {"note",
       {{"type", {"string", "null"}}, {"description", "Free text set with PATCH; null if none"}}},
      {"links",
       {{"type", "object"},
        {"description", "Where to read, cancel and reproduce the job"},
        {"additionalProperties", false},
        {"required", {"self", "result", "cancel", "request"}},
        {"properties",
         {{"self", Str("This job")},
          {"result", Str("Its result (409 until it has succeeded)")},
          {"cancel", Str("POST here to cancel it")},
          {"request", Str("The job as a request `cablessail run` takes")}}}}}};
}

void AddJobSchemas(json& s, const std::vector<std::string>& kind_names) {
  json properties = {
      {"id", Str("Job id (opaque)")}, {"kind", Ref("KindName")}, {"state", Ref("JobState")}};
  properties.update(JobRunProperties());
  properties.update(JobRecordProperties(kind_names));
  s["Job"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"id",         "kind",         "state",     "progress",         "eta_s",
                    "phase",      "live",         "sweep_id",  "sweep_index",      "reused_from",
                    "executor",   "slurm_job_id", "spec_hash", "engine_version",   "created_at",
                    "started_at", "finished_at",  "attempt",   "cancel_requested", "error",
                    "name",       "tags",         "project",   "created_by",       "note",
                    "links"}},
      {"properties", properties}};
  s["JobList"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"items", "next_cursor"}},
      {"properties",
       {{"items", {{"type", "array"}, {"items", Ref("Job")}, {"description", "Newest first"}}},
        {"next_cursor",
         {{"type", {"string", "null"}},
          {"description", "Pass as ?cursor= for the next page; null on the last"}}}}}};
}

// The kinds, presets and health documents.
void AddKindAndHealthSchemas(json& s) {
  const json kind_common = {{"name", Ref("KindName")},
                            {"summary", Str("What the kind computes")},
                            {"default_timeout_s",
                             {{"type", "number"},
                              {"x-unit", "s"},
                              {"description", "Run-time limit of a job of this kind, seconds"}}}};
  json summary_props = kind_common;
  summary_props["links"] = {{"type", "object"},
                            {"description", "Where to read the kind"},
                            {"additionalProperties", false},
                            {"required", {"self"}},
                            {"properties", {{"self", Str("The kind with its schemas")}}}};
  s["KindSummary"] = {{"type", "object"},
                      {"additionalProperties", false},
                      {"required", {"name", "summary", "default_timeout_s", "links"}},
                      {"properties", summary_props}};
  s["KindList"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"items"}},
      {"properties",
       {{"items",
         {{"type", "array"}, {"items", Ref("KindSummary")}, {"description", "Every kind"}}}}}};
  json detail_props = kind_common;
  detail_props["spec_schema"] = {{"type", "object"},
                                 {"description", "JSON Schema (2020-12) of the kind's spec"}};
  detail_props["result_schema"] = {{"type", "object"},
                                   {"description", "JSON Schema (2020-12) of its result"}};
  detail_props["spec_order"] = {
      {"type", "array"},
      {"items", {{"type", "string"}}},
      {"description",
       "The spec's top-level properties in the order the schema file writes them (what a form "
       "lists them by; spec_schema's properties are an unordered object)"}};
  s["Kind"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required",
       {"name", "summary", "default_timeout_s", "spec_schema", "spec_order", "result_schema"}},
      {"properties", detail_props}};
  s["Presets"] = {
      {"type", "object"},
      {"required", {"categories"}},
      {"properties",
       {{"categories",
         {{"type", "object"},
          {"description", "Category (boom, section, material, ...) → its presets"},
          {"additionalProperties",
           {{"type", "array"},
            {"items",
             {{"type", "object"},
              {"required", {"name", "source", "value"}},
              {"properties",
               {{"name", Str("Preset name, as accepted in a spec's `preset` field")},
                {"source",
                 {{"oneOf",
                   {{{"type", "string"}, {"description", "One reference for every number"}},
                    {{"type", "object"},
                     {"additionalProperties", {{"type", "string"}}},
                     {"description", "Per field (motors): field name → its reference"}}}},
                  {"description", "Where the numbers come from"}}},
                {"value",
                 {{"type", "object"},
                  {"description", "The numbers the name stands for (SI units)"}}}}}}}}}}}}}};
  s["Health"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required",
       {"status", "disk_full", "engine_version", "schema_version", "workers", "queue_depth"}},
      {"properties",
       {{"status",
         {{"enum", {"ok", "degraded"}},
          {"description", "ok while the service answers; degraded while the disk is full"}}},
        {"disk_full",
         {{"type", "boolean"},
          {"description",
           "The last write failed for want of disk space: writes answer 507 until one "
           "succeeds"}}},
        {"engine_version", Str("Engine version")},
        {"schema_version", {{"type", "integer"}, {"description", "SQLite schema version"}}},
        {"workers",
         {{"type", "integer"},
          {"minimum", 0},
          {"description", "Worker threads in this process (0: accept-only)"}}},
        {"queue_depth", {{"type", "integer"}, {"minimum", 0}, {"description", "Queued jobs"}}}}}};
}

// The envelope and service documents (not kind-specific).
void AddServiceSchemas(json& s, const std::vector<std::string>& kind_names) {
  AddEnvelopeSchemas(s, kind_names);
  AddJobSchemas(s, kind_names);
  AddKindAndHealthSchemas(s);
}

// The filters of GET /v1/jobs (api/list_query.cpp), as the server checks them.
json ListJobsParams() {
  const json str = {{"type", "string"}};
  const json name = {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.-]{1,64}$"}};
  const json time = {{"type", "string"}, {"pattern", "^\\d{4}-\\d{2}-\\d{2}(T.*)?$"}};
  return {
      Param("state", "query", Ref("JobState"), "Only jobs in this state", false),
      Param("kind", "query", Ref("KindName"), "Only jobs of this kind", false),
      Param("tag", "query",
            {{"type", "array"},
             {"maxItems", 32},
             {"items", {{"type", "string"}, {"minLength", 1}, {"maxLength", 64}}}},
            "Only jobs carrying every one of these tags (repeat ?tag= for each, at most 32)",
            false),
      Param("name", "query", {{"type", "string"}, {"minLength", 1}, {"maxLength", 200}},
            "Only jobs whose name contains this text", false),
      Param("created_by", "query", name, "Only jobs submitted by this user", false),
      Param("project", "query", name, "Only jobs of this project (within the token's scope)",
            false),
      Param("sweep", "query", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.-]{1,64}$"}},
            "Only the points (child jobs) of this sweep", false),
      Param("spec_hash", "query", {{"type", "string"}, {"pattern", "^[0-9a-f]{64}$"}},
            "Only jobs with this spec_hash: the same computation", false),
      Param("created_after", "query", time,
            "Created at or after this RFC 3339 date or UTC date-time", false),
      Param("created_before", "query", time,
            "Created at or before this RFC 3339 date or UTC date-time (a bare date: its end)",
            false),
      Param("finished_after", "query", time, "Finished at or after this date or UTC date-time",
            false),
      Param("finished_before", "query", time,
            "Finished at or before this date or UTC date-time (a bare date: its end)", false),
      Param("where", "query", {{"type", "array"}, {"maxItems", 16}, {"items", str}},
            "Field filters <JSON pointer><op><value>, pointer under /spec/ or /result/, op one of "
            "= != < <= > >=, value a number, true, false, null or a \"quoted\" string (repeat "
            "?where= for each, at most 16, all must hold); a pointer the kind's schema (without "
            "kind=: "
            "every kind's) cannot hold is a 422",
            false),
      Param("order_by", "query",
            {{"type", "string"}, {"pattern", "^-?(created_at|started_at|finished_at|/result/.+)$"}},
            "Sort key: created_at (default, newest first with -created_at), started_at, "
            "finished_at or a /result/ JSON pointer; a leading - sorts descending. By a "
            "result pointer: jobs with a number there first (in the chosen direction; true "
            "and false count as 1 and 0), then jobs with another value there, then jobs "
            "without one",
            false),
      Param("view", "query", {{"enum", {"full", "summary"}}, {"default", "full"}},
            "summary leaves out each job's spec", false),
      Param("limit", "query",
            {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}, {"default", 50}},
            "Page size (jobs per page)", false),
      Param("cursor", "query", str, "next_cursor of the previous page (opaque)", false)};
}

json JobPaths(const json& request_examples, const json& result_examples) {
  const json id = IdParam("Job id");
  json paths = json::object();
  paths["/v1/jobs"]["post"] = Operation(
      "submitJob", "Submit a job",
      {{"202", JsonResponse("Accepted and queued; Location names the job", Ref("Job"))},
       {"200", JsonResponse("Idempotent replay: the job first created with this key", Ref("Job"))},
       {"400", ProblemResponse("Malformed JSON")},
       {"413", ProblemResponse("Body larger than --max-body-bytes")},
       {"415", ProblemResponse("Not JSON")},
       {"422", ProblemResponse("Validation failed; errors[] names each field")},
       {"429", ProblemResponse("This token submits faster than its rate limit; Retry-After says "
                               "when to try again")}},
      {IdempotencyKeyParam("job")});
  paths["/v1/jobs"]["post"]["requestBody"] = {
      {"required", true}, {"content", JsonContent(Ref("JobRequest"), request_examples)}};
  paths["/v1/jobs"]["get"] = Operation(
      "listJobs", "List jobs, newest first",
      {{"200", JsonResponse("A page of jobs", Ref("JobList"))},
       {"422", ProblemResponse("Invalid query parameter; errors[] names it as /query/<name>")}},
      ListJobsParams());
  paths["/v1/jobs/{id}"]["get"] =
      Operation("getJob", "Get a job (ETag; If-None-Match gives 304; Retry-After while live)",
                {{"200", JsonResponse("The job", Ref("Job"))},
                 {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
                 {"404", ProblemResponse("No such job (or another project's)")}},
                {id, IfNoneMatchParam()});
  paths["/v1/jobs/{id}/result"]["get"] = Operation(
      "getJobResult", "Get a succeeded job's result (strong ETag, Cache-Control: immutable)",
      {{"200",
        {{"description",
          "The result; with ?table= the part of it at that pointer, as CSV with Accept: text/csv"},
         {"content",
          {{"application/json", {{"schema", Ref("JobResult")}, {"examples", result_examples}}},
           {"text/csv", {{"schema", {{"type", "string"}}}}}}}}},
       {"206",
        {{"description",
          "The byte ranges a Range header asked for (to resume a large result's download)"}}},
       {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
       {"404", ProblemResponse("No such job")},
       {"409", ProblemResponse("The job has not succeeded; the problem names its state")},
       {"416", ProblemResponse("The Range lies outside the result (Content-Range: bytes */size)")},
       {"422", ProblemResponse("?table= names no part of the result, or it is not a table")}},
      {id, IfNoneMatchParam(),
       Param("Range", "header", {{"type", "string"}},
             "bytes=<from>-<to>: only those bytes of the result (not with ?table=)", false),
       Param("table", "query", {{"type", "string"}},
             "A JSON pointer into the result (e.g. /sweeps/0/table): answer with that part only",
             false)});
  paths["/v1/jobs/{id}/cancel"]["post"] = Operation(
      "cancelJob", "Cancel a job (no request body)",
      {{"200", JsonResponse("Was queued: now cancelled", Ref("Job"))},
       {"202",
        JsonResponse("Running: cancellation requested, takes effect within 1 s", Ref("Job"))},
       {"403", ProblemResponse("A writer may cancel only its own jobs")},
       {"404", ProblemResponse("No such job")},
       {"409", ProblemResponse("Already finished")}},
      {id});
  return paths;
}

std::string TagOf(const std::string& path) {
  if (path.rfind("/v1/sweeps", 0) == 0) return "sweeps";
  if (path == "/v1/compare" || path == "/v1/audit" || path == "/v1/whoami") return "team";
  if (path == "/" || path == "/favicon.svg" || path.rfind("/assets/", 0) == 0) return "dashboard";
  return path.rfind("/v1/jobs", 0) == 0 ? "jobs" : "catalogue";
}

// Answers every operation may give besides its own: 400 for a request httplib or the UTF-8 check
// refuses; on a team server (--auth) 401 on every route but /healthz and /openapi.json, 403 where
// the token's role falls short; on a state-changing request the cross-site guard's 403 (no JSON
// body, no X-Requested-With, no token) and 503/507 when the store cannot write.
void AddCommonResponses(const std::string& method, json& op) {
  const std::string id = op["operationId"];
  auto& responses = op["responses"];
  if (!responses.contains("400"))
    responses["400"] = ProblemResponse(
        "Malformed request: broken HTTP, or a path, query or header that is not valid UTF-8 or "
        "holds control characters");
  if (id == "getHealth" || id == "getOpenApi" || id.rfind("getDashboard", 0) == 0) return;
  if (!responses.contains("401"))
    responses["401"] = ProblemResponse(
        "Team server: no bearer token, or it is invalid or revoked (WWW-Authenticate: Bearer)");
  const bool writes = method != "get";
  if ((writes || id == "listAudit") && !responses.contains("403"))
    responses["403"] = ProblemResponse("Team server: the token's role may not do this");
  if (!writes) return;
  if (!op.contains("requestBody")) {
    responses["403"]["description"] =
        responses["403"]["description"].get<std::string>() +
        "; on any server: no X-Requested-With header and no bearer token (cross-site guard)";
    op["parameters"].push_back(Param(
        "X-Requested-With", "header", {{"type", "string"}, {"minLength", 1}},
        "Any value: a bodiless POST must carry it (or a bearer token) so that a browser cannot "
        "send it cross-site; curl -X POST -H 'X-Requested-With: curl' ...",
        false));
  }
  responses["503"] =
      ProblemResponse("The database cannot be written now; nothing was stored (Retry-After: 5)");
  responses["507"] =
      ProblemResponse("The database's disk is full; nothing was stored (Retry-After: 5)");
}

// examples/<operationId>.json: {"status": N, "body": ...}, a real exchange, attached to that
// response (a JSON body to the JSON media types, a text body to text/csv); each operation also
// gets its tag, description and the common responses (AddCommonResponses).
void AttachExamples(json& paths) {
  for (auto& [path, item] : paths.items()) {
    for (auto& [method, op] : item.items()) {
      op["tags"] = {TagOf(path)};
      if (!op.contains("description")) op["description"] = op["summary"];
      AddCommonResponses(method, op);
      const json request = Example("requests/" + op["operationId"].get<std::string>());
      if (!request.is_null() && op.contains("requestBody")) {
        op["requestBody"]["content"]["application/json"]["examples"] = {
            {"captured",
             {{"summary", "The request of the captured exchange"}, {"value", request}}}};
      }
      const json example = Example(op["operationId"].get<std::string>());
      if (example.is_null()) continue;
      auto& media = op["responses"][std::to_string(example["status"].get<int>())]["content"];
      for (auto& [type, content] : media.items()) {
        const bool text = type.rfind("text/", 0) == 0;
        if (content.contains("examples") || text != example["body"].is_string()) continue;
        content["examples"] = {
            {"captured", {{"summary", "A real response"}, {"value", example["body"]}}}};
      }
    }
  }
}

void AddServicePaths(json& paths) {
  const json not_found = ProblemResponse("No such route");
  paths["/v1/kinds"]["get"] =
      Operation("listKinds", "List job kinds",
                {{"200", JsonResponse("Kinds", Ref("KindList"))}, {"404", not_found}});
  paths["/v1/kinds/{kind}"]["get"] = Operation(
      "getKind", "A kind with its spec and result JSON Schemas",
      {{"200", JsonResponse("The kind", Ref("Kind"))}, {"404", ProblemResponse("No such kind")}},
      {Param("kind", "path", Ref("KindName"), "Kind name", true)});
  paths["/v1/presets"]["get"] =
      Operation("listPresets", "Named presets by category",
                {{"200", JsonResponse("Presets", Ref("Presets"))}, {"404", not_found}});
  paths["/healthz"]["get"] =
      Operation("getHealth", "Liveness and store health",
                {{"200", JsonResponse("Healthy", Ref("Health"))}, {"404", not_found}});
  paths["/metrics"]["get"] =
      Operation("getMetrics", "Prometheus metrics",
                {{"200",
                  {{"description", "Prometheus text exposition format 0.0.4"},
                   {"content", {{"text/plain", {{"schema", {{"type", "string"}}}}}}}}},
                 {"404", not_found}});
  paths["/openapi.json"]["get"] =
      Operation("getOpenApi", "This document",
                {{"200", JsonResponse("OpenAPI 3.1", {{"type", "object"}})}, {"404", not_found}});
  // The dashboard (api/static_assets.cpp): web/dist, answered after the API's routes.
  const json page = {{"description", "The dashboard's page (ETag; If-None-Match gives 304)"},
                     {"content", {{"text/html", {{"schema", {{"type", "string"}}}}}}}};
  paths["/"]["get"] =
      Operation("getDashboard", "The dashboard (web/, built by scripts/serve.sh)",
                {{"200", page},
                 {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
                 {"404", ProblemResponse("The dashboard was not built (the problem says how)")}});
  paths["/assets/{file}"]["get"] =
      Operation("getDashboardAsset", "A hash-named script, style sheet or image of the dashboard",
                {{"200",
                  {{"description", "The file (Cache-Control: immutable; its name changes with it)"},
                   {"content",
                    {{"text/javascript", {{"schema", {{"type", "string"}}}}},
                     {"text/css", {{"schema", {{"type", "string"}}}}}}}}},
                 {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
                 {"404", ProblemResponse("No such file")}},
                {Param("file", "path", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.-]{1,200}$"}},
                       "File name as the dashboard's page links it, e.g. index-3f2a9c.js", true)});
  paths["/favicon.svg"]["get"] =
      Operation("getDashboardIcon", "The dashboard's icon",
                {{"200",
                  {{"description", "The icon"},
                   {"content", {{"image/svg+xml", {{"schema", {{"type", "string"}}}}}}}}},
                 {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
                 {"404", ProblemResponse("The dashboard was not built")}});
  AddSweepPaths(paths);
  AddTeamPaths(paths);
  AddPredictPaths(paths);
  AttachExamples(paths);
  AddResponseHeaders(paths);
  // Every GET answers HEAD too (same headers, no body); OpenAPI lists it once per path here.
  for (auto& [path, item] : paths.items()) {
    (void)path;
    if (!item.contains("get")) continue;
    json head = item["get"];
    head["operationId"] = head["operationId"].get<std::string>() + "Head";
    head["summary"] = "Headers of: " + head["summary"].get<std::string>();
    for (auto& [code, response] : head["responses"].items()) {
      (void)code;
      response.erase("content");
    }
    item["head"] = head;
  }
}

}  // namespace

json BuildOpenApi(const jobs::KindRegistry& kinds) {
  json schemas = json::object();
  json requests = json::array(), results = json::array();
  json request_examples = json::object(), result_examples = json::object();
  std::vector<std::string> names;
  for (const auto* kind : kinds.All()) names.push_back(kind->name());
  for (const auto* kind : kinds.All()) {
    const std::string spec_name = kind->name() + "_spec", result_name = kind->name() + "_result";
    Hoist(kind->spec_schema().schema(), spec_name, schemas);
    Hoist(kind->result_schema().schema(), result_name, schemas);
    // Named as the kind: a discriminator without mapping maps each `kind` value to the schema
    // of that name (OpenAPI 3.1 §4.8.25), so generated clients type `kind` right.
    const std::string request_name = kind->name();
    schemas[request_name] = {{"type", "object"},
                             {"required", {"kind", "spec"}},
                             {"additionalProperties", false},
                             {"description", "A " + kind->name() + " job: " + kind->summary()},
                             {"properties",
                              {{"kind", {{"const", kind->name()}, {"description", "The job kind"}}},
                               {"spec", Ref(spec_name)},
                               {"name",
                                {{"type", "string"},
                                 {"minLength", 1},
                                 {"maxLength", 200},
                                 {"description", "Free label shown with the job"}}},
                               {"tags", Ref("Tags")},
                               {"executor",
                                {{"type", "string"},
                                 {"enum", {"local", "slurm"}},
                                 {"description",
                                  "Run it here or on Slurm (422 if this server has no Slurm "
                                  "executor); default: the server's routing rule"}}}}}};
    requests.push_back(Ref(request_name));
    results.push_back(Ref(result_name));
    if (const auto example = Example(kind->name() + ".request"); !example.is_null())
      request_examples[kind->name()] = {{"summary", kind->summary()}, {"value", example}};
    if (const auto example = Example(kind->name() + ".result"); !example.is_null())
      result_examples[kind->name()] = {{"summary", "A real " + kind->name() + " result"},
                                       {"value", example}};
  }
  // No discriminator mapping: each request schema's `kind` const says it, and validators such
  // as ajv accept a discriminator only without one.
  schemas["JobRequest"] = {
      {"type", "object"}, {"oneOf", requests}, {"discriminator", {{"propertyName", "kind"}}}};
  schemas["JobResult"] = {
      {"anyOf", results},
      {"description", "The result of the job's kind (see GET /v1/kinds/{kind})"}};
  AddServiceSchemas(schemas, names);
  AddSweepSchemas(schemas);
  AddTeamSchemas(schemas);
  AddPredictSchemas(schemas);
  json paths = JobPaths(request_examples, result_examples);
  AddServicePaths(paths);
  return {
      {"openapi", "3.1.0"},
      {"info",
       {{"title", "cablessail"},
        {"version", jobs::EngineVersion()},
        {"license", {{"name", "Proprietary"}, {"identifier", "LicenseRef-cablessail"}}},
        {"contact", {{"name", "cablessail maintainers"}}},
        {"description",
         "Design analyses of the CABLESSail solar sail (Raab 2023) as jobs: POST a spec, poll the "
         "job, read the result. Errors are RFC 9457 problems naming each field."}}},
      {"jsonSchemaDialect", "https://json-schema.org/draft/2020-12/schema"},
      {"servers",
       {{{"url", "http://127.0.0.1:8080"}, {"description", "scripts/serve.sh default"}}}},
      {"security", {json::object(), {{"bearerAuth", json::array()}}}},
      {"tags",
       {{{"name", "jobs"}, {"description", "Submit, poll, read and cancel jobs"}},
        {{"name", "sweeps"},
         {"description", "Design studies: one request runs a kind over a set of points"}},
        {{"name", "team"}, {"description", "Comparing runs, the audit log, the caller's token"}},
        {{"name", "catalogue"}, {"description", "Kinds, presets, health, metrics"}},
        {{"name", "dashboard"}, {"description", "The browser dashboard's page and files"}}}},
      {"paths", paths},
      {"components",
       {{"schemas", schemas},
        {"securitySchemes",
         {{"bearerAuth",
           {{"type", "http"},
            {"scheme", "bearer"},
            {"description",
             "A team token (Authorization: Bearer TOKEN), where the server "
             "requires one"}}}}}}}};
}

}  // namespace cablessail::api
