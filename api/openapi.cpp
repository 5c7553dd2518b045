// OpenAPI 3.1 document built from the same schemas the server validates with. Each kind's schema
// carries its definitions bundled in $defs (so /v1/kinds/{kind} serves self-contained schemas);
// here they are hoisted into components.schemas once, shared definitions (schemas/common.json)
// under one name, so generated clients get one type per definition.
#include <stdexcept>

#include "api/http_api.hpp"
#include "jobs/kind.hpp"

namespace cablessail::api {

using jobs::json;

namespace {

json Ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

// Real requests and responses captured from a server (schemas/examples/, made by
// tools/contract/capture-examples.sh), compiled in with the schemas; null when absent.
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

json JsonContent(const json& schema, const json& examples = nullptr) {
  json media = {{"schema", schema}};
  if (examples.is_object() && !examples.empty()) media["examples"] = examples;
  return {{"application/json", media}};
}

json JsonResponse(const std::string& description, const json& schema,
                  const json& examples = nullptr) {
  return {{"description", description}, {"content", JsonContent(schema, examples)}};
}

json ProblemResponse(const std::string& description) {
  return {{"description", description},
          {"content", {{"application/problem+json", {{"schema", Ref("Problem")}}}}}};
}

json Str(const std::string& description) {
  return {{"type", "string"}, {"description", description}};
}

// The envelope and service documents (not kind-specific).
void AddServiceSchemas(json& s, const std::vector<std::string>& kind_names) {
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
           {"invalid_spec", "error", "timeout", "worker_lost", "did_not_converge", "cancelled"}},
          {"description", "For job errors: why the job failed"}}},
        {"errors",
         {{"type", "array"},
          {"items", Ref("FieldError")},
          {"description", "One entry per field that broke a rule (empty if none)"}}}}}};
  s["JobState"] = {{"enum", {"queued", "running", "succeeded", "failed", "cancelled"}},
                   {"description", "queued → running → succeeded | failed | cancelled"}};
  s["KindName"] = {{"enum", kind_names}, {"description", "A job kind (GET /v1/kinds)"}};
  s["Tags"] = {{"type", "array"},
               {"maxItems", 32},
               {"description", "Labels to filter listings by (GET /v1/jobs?tag=)"},
               {"items", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_.:=-]{1,64}$"}}}};
  const json nullable_time = {{"type", {"string", "null"}},
                              {"format", "date-time"},
                              {"description", "RFC 3339 UTC; null until it happens"}};
  json spec_refs = json::array();
  for (const auto& k : kind_names) spec_refs.push_back(Ref(k + "_spec"));
  s["Job"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"id",         "kind",         "state",     "progress",         "eta_s",
                    "phase",      "live",         "sweep_id",  "sweep_index",      "reused_from",
                    "executor",   "slurm_job_id", "spec_hash", "engine_version",   "created_at",
                    "started_at", "finished_at",  "attempt",   "cancel_requested", "error",
                    "name",       "tags",         "project",   "created_by",       "note",
                    "links"}},
      {"properties",
       {{"id", Str("Job id (opaque)")},
        {"kind", Ref("KindName")},
        {"state", Ref("JobState")},
        {"progress",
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
           "sweep); null if the kind reports none"}}},
        {"live",
         {{"type", {"object", "null"}},
          {"description",
           "The kind's live numbers for the phase, kept after the job ends "
           "(nn_fk training: epoch, epochs, training_loss and validation_loss, "
           "standardised half-MSE of Eq 3.17, dimensionless; tension_sweep: "
           "points_done of points, model, cable_radius_m in m); null if none"}}},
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
          {"additionalProperties", false},
          {"required", {"self", "result", "cancel", "request"}},
          {"properties",
           {{"self", Str("This job")},
            {"result", Str("Its result (409 until it has succeeded)")},
            {"cancel", Str("POST here to cancel it")},
            {"request", Str("The job as a request `cablessail run` takes")}}}}}}}};
  s["JobList"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"items", "next_cursor"}},
      {"properties",
       {{"items", {{"type", "array"}, {"items", Ref("Job")}, {"description", "Newest first"}}},
        {"next_cursor",
         {{"type", {"string", "null"}},
          {"description", "Pass as ?cursor= for the next page; null on the last"}}}}}};
  const json kind_common = {{"name", Ref("KindName")},
                            {"summary", Str("What the kind computes")},
                            {"default_timeout_s",
                             {{"type", "number"},
                              {"x-unit", "s"},
                              {"description", "Run-time limit of a job of this kind, seconds"}}}};
  json summary_props = kind_common;
  summary_props["links"] = {{"type", "object"},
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
  s["Kind"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"name", "summary", "default_timeout_s", "spec_schema", "result_schema"}},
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
                {"source", Str("Where the numbers come from")},
                {"value",
                 {{"type", "object"},
                  {"description", "The numbers the name stands for (SI units)"}}}}}}}}}}}}}};
  s["Health"] = {
      {"type", "object"},
      {"additionalProperties", false},
      {"required", {"status", "engine_version", "schema_version", "workers", "queue_depth"}},
      {"properties",
       {{"status", {{"const", "ok"}, {"description", "ok while the service answers"}}},
        {"engine_version", Str("Engine version")},
        {"schema_version", {{"type", "integer"}, {"description", "SQLite schema version"}}},
        {"workers",
         {{"type", "integer"},
          {"minimum", 0},
          {"description", "Worker threads in this process (0: accept-only)"}}},
        {"queue_depth", {{"type", "integer"}, {"minimum", 0}, {"description", "Queued jobs"}}}}}};
}

json Param(const std::string& name, const std::string& in, const json& schema,
           const std::string& description, bool required) {
  return {{"name", name},
          {"in", in},
          {"required", required},
          {"schema", schema},
          {"description", description}};
}

const json kIdParam =
    Param("id", "path", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_-]{1,64}$"}}, "Job id", true);

json Operation(const std::string& id, const std::string& summary, json responses,
               json parameters = json::array()) {
  json op = {{"operationId", id}, {"summary", summary}, {"responses", std::move(responses)}};
  if (!parameters.empty()) op["parameters"] = std::move(parameters);
  return op;
}

json JobPaths(const json& request_examples, const json& result_examples) {
  json paths = json::object();
  paths["/v1/jobs"]["post"] = Operation(
      "submitJob", "Submit a job",
      {{"202", JsonResponse("Accepted and queued; Location names the job", Ref("Job"))},
       {"200", JsonResponse("Idempotent replay: the job first created with this key", Ref("Job"))},
       {"400", ProblemResponse("Malformed JSON")},
       {"413", ProblemResponse("Body too large")},
       {"415", ProblemResponse("Not JSON")},
       {"422", ProblemResponse("Validation failed; errors[] names each field")}},
      {Param("Idempotency-Key", "header",
             {{"type", "string"}, {"minLength", 1}, {"maxLength", 200}},
             "Same key + same body → the same job (200); another body → 422", false)});
  paths["/v1/jobs"]["post"]["requestBody"] = {
      {"required", true}, {"content", JsonContent(Ref("JobRequest"), request_examples)}};
  paths["/v1/jobs"]["get"] = Operation(
      "listJobs", "List jobs, newest first",
      {{"200", JsonResponse("A page of jobs", Ref("JobList"))},
       {"422", ProblemResponse("Invalid query parameter")}},
      {Param("state", "query", Ref("JobState"), "Only jobs in this state", false),
       Param("kind", "query", Ref("KindName"), "Only jobs of this kind", false),
       Param("tag", "query", {{"type", "string"}}, "Only jobs carrying this tag", false),
       Param("limit", "query",
             {{"type", "integer"}, {"minimum", 1}, {"maximum", 1000}, {"default", 50}}, "Page size",
             false),
       Param("cursor", "query", {{"type", "string"}}, "next_cursor of the previous page", false)});
  paths["/v1/jobs/{id}"]["get"] = Operation(
      "getJob", "Get a job (ETag; If-None-Match gives 304; Retry-After while live)",
      {{"200", JsonResponse("The job", Ref("Job"))},
       {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
       {"404", ProblemResponse("No such job")}},
      {kIdParam,
       Param("If-None-Match", "header", {{"type", "string"}}, "An ETag from before", false)});
  paths["/v1/jobs/{id}/result"]["get"] = Operation(
      "getJobResult", "Get a succeeded job's result (strong ETag, Cache-Control: immutable)",
      {{"200", JsonResponse("The result", Ref("JobResult"), result_examples)},
       {"304", {{"description", "Not modified since the ETag sent in If-None-Match"}}},
       {"404", ProblemResponse("No such job")},
       {"409", ProblemResponse("The job has not succeeded; the problem names its state")}},
      {kIdParam,
       Param("If-None-Match", "header", {{"type", "string"}}, "An ETag from before", false)});
  paths["/v1/jobs/{id}/cancel"]["post"] = Operation(
      "cancelJob", "Cancel a job (no request body)",
      {{"200", JsonResponse("Was queued: now cancelled", Ref("Job"))},
       {"202",
        JsonResponse("Running: cancellation requested, takes effect within 1 s", Ref("Job"))},
       {"404", ProblemResponse("No such job")},
       {"409", ProblemResponse("Already finished")}},
      {kIdParam});
  return paths;
}

// examples/<operationId>.json: {"status": N, "body": ...}, a real exchange; attached to that
// response, with a description, tag and the security of every operation.
void AttachExamples(json& paths) {
  for (auto& [path, item] : paths.items()) {
    for (auto& [method, op] : item.items()) {
      (void)method;
      op["tags"] = {path.rfind("/v1/jobs", 0) == 0 ? "jobs" : "catalogue"};
      if (!op.contains("description")) op["description"] = op["summary"];
      const json example = Example(op["operationId"].get<std::string>());
      if (example.is_null()) continue;
      auto& media = op["responses"][std::to_string(example["status"].get<int>())]["content"];
      for (auto& [type, content] : media.items()) {
        (void)type;
        if (!content.contains("examples"))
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
  AttachExamples(paths);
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
        {{"name", "catalogue"}, {"description", "Kinds, presets, health, metrics"}}}},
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
