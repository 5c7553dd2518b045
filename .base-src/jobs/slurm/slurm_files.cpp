#include "jobs/slurm/slurm_files.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "jobs/core/canonical.hpp"
#include "jobs/store/atomic_file.hpp"

namespace cablessail::jobs {
namespace {

constexpr const char* kMagic = "cablessail-result 1 ";

std::string ResultBytes(const ChildResult& r) {
  return kMagic + std::string(StateName(r.state)) + " " + std::to_string(r.payload.size()) + " " +
         Sha256Hex(r.payload) + "\n" + r.payload;
}

// Test-only fault injection (CABLESSAIL_FAILPOINT=truncate_result_attempt_1): a child's first
// attempt leaves half a result file at its final name, as a writer without rename would when
// its node died mid-write. The service must reject it and run the child again.
bool TruncateFailpoint(int attempt) {
  const char* fp = std::getenv("CABLESSAIL_FAILPOINT");
  return fp != nullptr && std::string(fp) == "truncate_result_attempt_1" && attempt == 1;
}

}  // namespace

std::string TaskFileName(int task) { return "task-" + std::to_string(task) + ".json"; }
std::string ResultFileName(const std::string& job_id) { return job_id + ".res"; }

void WriteTaskFile(const std::string& path, const std::vector<ChunkChild>& children) {
  // The stored canonical spec text is spliced in as it is: the task parses exactly those bytes.
  std::string text = "{\"children\":[";
  for (size_t i = 0; i < children.size(); ++i) {
    const auto& c = children[i];
    if (i) text += ",";
    text += "{\"attempt\":" + std::to_string(c.attempt) + ",\"id\":" + json(c.id).dump() +
            ",\"kind\":" + json(c.kind).dump() + ",\"spec\":" + c.spec + "}";
  }
  text += "]}\n";
  WriteFileAtomically(path, text);
}

std::vector<ChunkChild> ReadTaskFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const json doc = json::parse(in);
  std::vector<ChunkChild> out;
  for (const auto& c : doc.at("children")) {
    out.push_back({c.at("id").get<std::string>(), c.at("kind").get<std::string>(),
                   CanonicalJson(c.at("spec")), c.at("attempt").get<int>()});
  }
  return out;
}

void WriteResultFile(const std::string& path, const ChildResult& r) {
  WriteFileAtomically(path, ResultBytes(r));
}

std::optional<ChildResult> ReadResultFile(const std::string& path, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const auto reject = [&](const std::string& reason) -> std::optional<ChildResult> {
    if (why) *why = reason;
    return std::nullopt;
  };
  const auto eol = bytes.find('\n');
  if (eol == std::string::npos || bytes.compare(0, std::char_traits<char>::length(kMagic), kMagic))
    return reject("no complete header line");
  std::istringstream header(bytes.substr(0, eol));
  std::string magic, version, state_name, sha;
  size_t length = 0;
  const bool parsed = static_cast<bool>(header >> magic >> version >> state_name >> length >> sha);
  const auto state = ParseState(state_name);
  if (!parsed || (state != JobState::kSucceeded && state != JobState::kFailed))
    return reject("malformed header");
  ChildResult r{*state, bytes.substr(eol + 1)};
  if (r.payload.size() != length) {
    return reject("payload is " + std::to_string(r.payload.size()) + " bytes, header says " +
                  std::to_string(length));
  }
  if (Sha256Hex(r.payload) != sha) return reject("checksum mismatch");
  return r;
}

int RunChunk(const std::string& dir, int task, const KindRegistry& kinds) {
  const auto children = ReadTaskFile(dir + "/" + TaskFileName(task));
  const std::string results = dir + "/results";
  std::filesystem::create_directories(results);
  engine::mission::MissionMemo memo;
  int missing = 0;
  for (const auto& c : children) {
    const std::string path = results + "/" + ResultFileName(c.id);
    if (ReadResultFile(path)) continue;  // done by an earlier run of this task
    ChildResult r;
    const JobKind* kind = kinds.Find(c.kind);
    if (kind == nullptr) {
      Problem p = MakeProblem(Code::kInternal, "this binary has no kind '" + c.kind + "'");
      p.reason = "error";
      r = {JobState::kFailed, p.ToJson().dump()};
    } else {
      RunContext context;
      context.mission_memo = &memo;
      RunOutcome outcome = kind->Run(json::parse(c.spec), context);
      r = outcome.result ? ChildResult{JobState::kSucceeded, outcome.result->dump()}
                         : ChildResult{JobState::kFailed, outcome.error.ToJson().dump()};
    }
    try {
      if (TruncateFailpoint(c.attempt)) {
        const std::string bytes = ResultBytes(r);
        std::ofstream(path, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
        continue;
      }
      WriteResultFile(path, r);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "cablessail run-chunk: %s\n", e.what());
      ++missing;
    }
  }
  return missing == 0 ? 0 : 1;
}

}  // namespace cablessail::jobs
