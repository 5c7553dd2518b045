#include "jobs/core/kind.hpp"

#include "jobs/core/job_state.hpp"

#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "jobs/core/canonical.hpp"

namespace cablessail::jobs {

std::string EngineVersion() { return CABLESSAIL_VERSION; }

namespace {

json ParseEmbedded(const std::string& file_name) {
  const auto& all = EmbeddedSchemas();
  const auto it = all.find(file_name);
  if (it == all.end()) throw std::runtime_error("schema not compiled in: " + file_name);
  return json::parse(it->second);
}

// Rewrites refs "<file>#/$defs/X" to "#/$defs/<stem>.X" (and, inside a bundled file, its local
// "#/$defs/X" likewise), collecting the files referenced.
void RewriteRefs(json& node, const std::string& local_stem, std::set<std::string>& files) {
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (it.key() == "$ref" && it.value().is_string()) {
        const std::string ref = it.value();
        const auto hash = ref.find("#/$defs/");
        if (hash == std::string::npos) continue;
        const std::string file = ref.substr(0, hash), def = ref.substr(hash + 8);
        if (!file.empty()) {
          files.insert(file);
          it.value() = "#/$defs/" + file.substr(0, file.find('.')) + "." + def;
        } else if (!local_stem.empty()) {
          it.value() = "#/$defs/" + local_stem + "." + def;
        }
      } else {
        RewriteRefs(it.value(), local_stem, files);
      }
    }
  } else if (node.is_array()) {
    for (auto& v : node) RewriteRefs(v, local_stem, files);
  }
}

}  // namespace

json LoadSchema(const std::string& file_name) {
  json schema = ParseEmbedded(file_name);
  // Bundle: definitions shared between kinds live in schemas/common.json and are copied into
  // each schema's $defs, so every document the server serves is self-contained.
  std::set<std::string> files, done;
  RewriteRefs(schema, "", files);
  while (!files.empty()) {
    const std::string file = *files.begin();
    files.erase(files.begin());
    if (!done.insert(file).second) continue;
    json other = ParseEmbedded(file);
    const std::string stem = file.substr(0, file.find('.'));
    RewriteRefs(other, stem, files);
    for (auto it = other["$defs"].begin(); it != other["$defs"].end(); ++it) {
      schema["$defs"][stem + "." + it.key()] = it.value();
    }
  }
  return schema;
}

JobKind::JobKind(std::string name, std::string summary, double default_timeout_s)
    : JobKind(name, std::move(summary), default_timeout_s, LoadSchema(name + ".spec.json"),
              LoadSchema(name + ".result.json")) {}

JobKind::JobKind(std::string name, std::string summary, double default_timeout_s, json spec_schema,
                 json result_schema)
    : name_(std::move(name)),
      summary_(std::move(summary)),
      default_timeout_s_(default_timeout_s),
      spec_schema_(std::make_unique<SchemaValidator>(std::move(spec_schema))),
      result_schema_(std::make_unique<SchemaValidator>(std::move(result_schema))) {}

std::optional<json> JobKind::Normalize(const json& spec, engine::FieldErrors& errors) const {
  const size_t before = errors.size();
  spec_schema_->Validate(spec, errors);
  if (errors.size() != before) return std::nullopt;
  json normalized = spec;
  try {
    spec_schema_->FillDefaults(normalized);
    DoNormalize(normalized, errors);
  } catch (const std::exception& e) {
    // A kind's bug must not take the server down; the caller reports it as a 422 on the spec.
    errors.push_back({"", std::string("could not be normalised: ") + e.what()});
  }
  if (errors.size() != before) return std::nullopt;
  return normalized;
}

namespace {

// Whether `j` holds a non-finite number; `where` gets the JSON pointer's tokens to the first one,
// innermost first. (Every result is checked: the pointer is built only for the one found.)
bool FindNonFinite(const json& j, std::vector<std::string>& where) {
  if (j.is_number_float()) return !std::isfinite(j.get<double>());
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!FindNonFinite(it.value(), where)) continue;
      where.push_back(it.key());
      return true;
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      if (!FindNonFinite(j[i], where)) continue;
      where.push_back(std::to_string(i));
      return true;
    }
  }
  return false;
}

// JSON pointer of the first non-finite number in `j` (nlohmann would print NaN as null).
std::optional<std::string> FirstNonFinite(const json& j) {
  std::vector<std::string> where;
  if (!FindNonFinite(j, where)) return std::nullopt;
  std::string path;
  for (auto token = where.rbegin(); token != where.rend(); ++token) {
    path = JsonPointerAppend(path, *token);
  }
  return path.empty() ? "/" : path;
}

}  // namespace

RunOutcome JobKind::Run(const json& normalized_spec, const RunContext& context) const {
  RunOutcome outcome;
  const auto start = std::chrono::steady_clock::now();
  try {
    json result = DoRun(normalized_spec, context);
    // The last line of defence: a NaN or infinity never leaves the server.
    if (auto where = FirstNonFinite(result)) {
      throw JobFailure{"error", "the computation produced a non-finite number at " + *where +
                                    " (overflow or an unstable solve); no result is stored"};
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result["engine_version"] = EngineVersion();
    result["spec_hash"] = SpecHash(name_, normalized_spec);
    result["wall_time_s"] = wall;
    outcome.result = std::move(result);
  } catch (const engine::Cancelled&) {
    outcome.cancelled = true;
    outcome.error = MakeProblem(Code::kConflict, "the job was stopped before it finished");
    outcome.error.reason = StateName(JobState::kCancelled);  // the state it ends in
  } catch (const JobFailure& failure) {
    outcome.error = MakeProblem(Code::kUnprocessable, failure.detail);
    outcome.error.title = "Job failed";
    outcome.error.reason = failure.reason;
  } catch (const std::exception& e) {
    outcome.error = MakeProblem(Code::kInternal, std::string("the job raised: ") + e.what());
    outcome.error.title = "Job failed";
    outcome.error.reason = "error";
  }
  return outcome;
}

void KindRegistry::Add(std::unique_ptr<JobKind> kind) {
  const std::string name = kind->name();
  kinds_[name] = std::move(kind);
}

const JobKind* KindRegistry::Find(const std::string& name) const {
  const auto it = kinds_.find(name);
  return it == kinds_.end() ? nullptr : it->second.get();
}

std::vector<const JobKind*> KindRegistry::All() const {
  std::vector<const JobKind*> out;
  for (const auto& [name, kind] : kinds_) out.push_back(kind.get());
  return out;
}

}  // namespace cablessail::jobs
