#include "api/list_query.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string_view>

#include "jobs/auth/auth.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::api {
namespace {

bool AllOf(const std::string& s, int (*pred)(int)) {
  return std::all_of(s.begin(), s.end(),
                     [&](char c) { return pred(static_cast<unsigned char>(c)); });
}

// RFC 3339 date or UTC date-time → the store's "YYYY-MM-DDTHH:MM:SS.mmmZ" (text order = time
// order). `end_of_day`: a bare date as an upper bound means its last millisecond.
std::optional<std::string> NormalizeTime(const std::string& v, bool end_of_day) {
  const auto digits = [&](size_t at, size_t n) {
    return v.size() >= at + n && AllOf(v.substr(at, n), isdigit);
  };
  if (!digits(0, 4) || v.size() < 10 || v[4] != '-' || !digits(5, 2) || v[7] != '-' ||
      !digits(8, 2)) {
    return std::nullopt;
  }
  const int month = std::stoi(v.substr(5, 2)), day = std::stoi(v.substr(8, 2));
  if (month < 1 || month > 12 || day < 1 || day > 31) return std::nullopt;
  if (v.size() == 10) return v + (end_of_day ? "T23:59:59.999Z" : "T00:00:00.000Z");
  if (v.size() < 20 || (v[10] != 'T' && v[10] != 't') || !digits(11, 2) || v[13] != ':' ||
      !digits(14, 2) || v[16] != ':' || !digits(17, 2) || (v.back() != 'Z' && v.back() != 'z')) {
    return std::nullopt;
  }
  if (std::stoi(v.substr(11, 2)) > 23 || std::stoi(v.substr(14, 2)) > 59 ||
      std::stoi(v.substr(17, 2)) > 60) {
    return std::nullopt;
  }
  std::string ms = "000";
  if (v.size() > 20) {
    if (v[19] != '.' || !digits(20, v.size() - 21) || v.size() == 21) return std::nullopt;
    const std::string frac = v.substr(20, v.size() - 21);
    for (size_t i = 0; i < 3 && i < frac.size(); ++i) ms[i] = frac[i];
  }
  return v.substr(0, 10) + "T" + v.substr(11, 8) + "." + ms + "Z";
}

// "/result/a/b" → "/a/b" when every segment is an object key the result_numbers index holds
// ([A-Za-z_][A-Za-z0-9_]*), else "" (the pointer reaches through an array or an odd key).
std::string ResultIndexPointer(const std::string& pointer) {
  const std::string_view prefix = "/result";
  if (pointer.rfind("/result/", 0) != 0) return "";
  const std::string_view rest = std::string_view(pointer).substr(prefix.size());
  for (size_t at = 0; at < rest.size();) {  // each "/segment"
    const size_t next = rest.find('/', at + 1);
    const auto segment =
        rest.substr(at + 1, next == std::string_view::npos ? rest.npos : next - at - 1);
    if (!jobs::IsIndexableKey(segment)) return "";
    if (next == std::string_view::npos) break;
    at = next;
  }
  return std::string(rest);
}

// "<pointer><op><value>" with op one of = != < <= > >=.
bool ParseWhere(const std::string& text, jobs::FieldFilter& f, std::string& error) {
  const size_t at = text.find_first_of("=!<>");
  if (at == std::string::npos) {
    error = "must be <JSON pointer><op><value> with op one of = != < <= > >=";
    return false;
  }
  std::string document;
  const auto path = PointerToJsonPath(text.substr(0, at), document, error);
  if (!path) return false;
  f.on_result = document == "result";
  f.path = *path;
  if (f.on_result) f.index_pointer = ResultIndexPointer(text.substr(0, at));
  std::string rest = text.substr(at);
  for (const std::string_view op : {"<=", ">=", "!=", "=", "<", ">"}) {
    if (std::string_view(rest).substr(0, op.size()) == op) {
      f.op = std::string(op);
      rest.erase(0, op.size());
      break;
    }
  }
  if (f.op.empty()) {
    error = "must be <JSON pointer><op><value> with op one of = != < <= > >=";
    return false;
  }
  if (rest == "null") {
    if (f.op != "=" && f.op != "!=") {
      error = "null compares only with = or !=";
      return false;
    }
    f.value = std::monostate{};
    return true;
  }
  if (rest == "true" || rest == "false") {
    f.value = rest == "true" ? 1.0 : 0.0;  // json_extract gives 1/0 for booleans
    return true;
  }
  if (rest.size() >= 2 && rest.front() == '"' && rest.back() == '"') {
    f.value = rest.substr(1, rest.size() - 2);
    return true;
  }
  char* end = nullptr;
  const double number = std::strtod(rest.c_str(), &end);
  if (!rest.empty() && end == rest.c_str() + rest.size() && std::isfinite(number) &&
      !std::isspace(static_cast<unsigned char>(rest[0]))) {
    f.value = number;
  } else if (f.op != "=" && f.op != "!=") {
    error = "< <= > >= compare numbers (or a \"quoted\" string); '" + rest + "' is neither";
    return false;
  } else {
    f.value = rest;
  }
  return true;
}

std::optional<std::string> Base64UrlDecode(const std::string& in) {
  static constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  int val = 0, bits = -8;
  for (char c : in) {
    const char* p = std::strchr(kB64, c);
    if (p == nullptr || c == '\0') return std::nullopt;
    val = ((val << 6) + static_cast<int>(p - kB64)) & 0xFFFFFF;
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

}  // namespace

std::optional<std::string> PointerToJsonPath(const std::string& pointer, std::string& document,
                                             std::string& error) {
  if (pointer.rfind("/spec/", 0) == 0) {
    document = "spec";
  } else if (pointer.rfind("/result/", 0) == 0) {
    document = "result";
  } else {
    error = "the JSON pointer must start with /spec/ or /result/";
    return std::nullopt;
  }
  std::string path = "$";
  size_t start = document.size() + 2;
  int depth = 0;
  while (start <= pointer.size()) {
    const size_t slash = pointer.find('/', start);
    const std::string token =
        pointer.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (token.empty() || token.size() > 64 || !std::all_of(token.begin(), token.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
        })) {
      error = "each JSON pointer segment must be 1 to 64 of letters, digits, _ and -";
      return std::nullopt;
    }
    if (++depth > 16) {
      error = "the JSON pointer is deeper than 16 segments";
      return std::nullopt;
    }
    path += AllOf(token, isdigit) && token.size() < 10 ? "[" + token + "]" : ".\"" + token + "\"";
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return path;
}

namespace {

// One pass over a GET /v1/jobs query: each step fills its part of the filter and adds the errors
// of its parameters, in the order the steps run (the order the errors are reported in).
struct ListQuery {
  const QueryParams& params;
  jobs::ListFilter& filter;
  engine::FieldErrors errors;
  std::map<std::string, std::string> single;  // parameters that may appear once

  void Bad(const std::string& name, std::string message) {
    errors.push_back({"/query/" + name, std::move(message)});
  }
  std::optional<std::string> Get(const char* name) const {
    const auto it = single.find(name);
    return it == single.end() ? std::nullopt : std::optional<std::string>(it->second);
  }

  void ReadSingles() {
    static const auto& kSingle = *new const std::set<std::string>{
        "state",     "kind",          "name",           "created_by",     "project",
        "spec_hash", "created_after", "created_before", "finished_after", "finished_before",
        "order_by",  "view",          "limit",          "cursor",         "sweep"};
    static const auto& kMulti = *new const std::set<std::string>{"tag", "where"};
    for (const auto& [name, value] : params) {
      if (kMulti.count(name)) continue;
      if (!kSingle.count(name)) {
        Bad(name, "is not a known parameter");
      } else if (!single.emplace(name, value).second && single[name] != value) {
        Bad(name, "may be given only once");
      }
    }
  }

  // state, kind, name, created_by, project, sweep, spec_hash.
  void ParseFields(const jobs::KindRegistry& kinds) {
    if (const auto state = Get("state")) {
      filter.state = jobs::ParseState(*state);
      if (!filter.state) Bad("state", "must be one of " + jobs::StateNames());
    }
    if ((filter.kind = Get("kind")) && !kinds.Find(*filter.kind))
      Bad("kind", "is not a known kind");
    if ((filter.name_contains = Get("name")) &&
        (filter.name_contains->empty() || filter.name_contains->size() > 200)) {
      Bad("name", "must be 1 to 200 characters");
    }
    for (const char* who : {"created_by", "project"}) {
      auto v = Get(who);
      if (v && !jobs::IsValidName(*v)) Bad(who, "must be 1 to 64 of letters, digits, _ . -");
      (std::string(who) == "project" ? filter.project : filter.created_by) = v;
    }
    if ((filter.sweep = Get("sweep")) && !jobs::IsValidName(*filter.sweep)) {
      Bad("sweep", "is not a sweep id");
    }
    if ((filter.spec_hash = Get("spec_hash")) &&
        (filter.spec_hash->size() != 64 || !AllOf(*filter.spec_hash, isxdigit))) {
      Bad("spec_hash", "must be 64 hex digits");
    }
  }

  void ParseTimes() {
    const std::pair<const char*, std::optional<std::string>*> times[] = {
        {"created_after", &filter.created_from},
        {"created_before", &filter.created_to},
        {"finished_after", &filter.finished_from},
        {"finished_before", &filter.finished_to}};
    for (const auto& [name, slot] : times) {
      if (auto v = Get(name)) {
        *slot = NormalizeTime(*v, std::strstr(name, "before") != nullptr);
        if (!*slot) Bad(name, "must be an RFC 3339 date or UTC date-time (2026-12-16T15:00:00Z)");
      }
    }
  }

  // A where= pointer must be one the kind's spec or result schema can hold (any kind's without
  // kind=): a misspelt field would otherwise match nothing and look like an empty store.
  bool KnownWherePointer(const std::string& text, const jobs::KindRegistry& kinds) {
    const std::string pointer = text.substr(0, text.find_first_of("=!<>"));
    const bool on_result = pointer.rfind("/result/", 0) == 0;
    const std::string inner = pointer.substr(on_result ? 7 : 5);
    const jobs::JobKind* only = filter.kind ? kinds.Find(*filter.kind) : nullptr;
    if (filter.kind && only == nullptr) return true;  // kind= is reported already
    for (const auto* kind : kinds.All()) {
      if (only != nullptr && kind != only) continue;
      const auto& schema = on_result ? kind->result_schema() : kind->spec_schema();
      if (jobs::SchemaHasPath(schema.schema(), inner)) return true;
    }
    const std::string document = on_result ? " result" : " spec";
    Bad("where", pointer + " is not a field of " +
                     (only ? "any " + only->name() + document : "any kind's" + document) +
                     " (GET /v1/kinds/{kind} has the schemas)");
    return false;
  }

  // tag and where, which may repeat.
  void ParseRepeated(const jobs::KindRegistry& kinds) {
    int n_tags = 0, n_where = 0;
    for (const auto& [name, value] : params) {
      if (name == "tag") {
        if (++n_tags > 32) {
          Bad("tag", "at most 32 tags");
          break;
        }
        if (value.empty() || value.size() > 64) Bad("tag", "must be 1 to 64 characters");
        filter.tags.push_back(value);
      } else if (name == "where") {
        if (++n_where > 16) {
          Bad("where", "at most 16 filters");
          break;
        }
        jobs::FieldFilter f;
        std::string error;
        if (!ParseWhere(value, f, error)) {
          Bad("where", error);
        } else if (KnownWherePointer(value, kinds)) {
          filter.where.push_back(std::move(f));
        }
      }
    }
  }

  void ParseOrder() {
    auto order = Get("order_by");
    if (!order) return;
    filter.descending = !order->empty() && (*order)[0] == '-';
    const std::string key = filter.descending ? order->substr(1) : *order;
    if (key == "created_at" || key == "started_at" || key == "finished_at") {
      if (!(key == "created_at" && filter.descending)) filter.order_column = key;
    } else if (key.rfind("/result/", 0) == 0) {
      std::string document, error;
      filter.order_result_path = PointerToJsonPath(key, document, error);
      if (!filter.order_result_path) Bad("order_by", error);
      filter.order_index_pointer = ResultIndexPointer(key);
    } else {
      Bad("order_by",
          "must be created_at, started_at, finished_at or a /result/ JSON pointer, with - for "
          "descending");
    }
  }

  // view, limit, cursor (whose kind depends on the order).
  void ParsePage(bool& summary) {
    if (auto view = Get("view")) {
      summary = *view == "summary";
      if (*view != "summary" && *view != "full") Bad("view", "must be full or summary");
    }
    if (auto text = Get("limit")) {
      const bool digits = !text->empty() && text->size() <= 4 && AllOf(*text, isdigit);
      const int limit = digits ? std::stoi(*text) : 0;
      if (limit < 1 || limit > 1000) {
        Bad("limit", "must be an integer from 1 to 1000");
      } else {
        filter.limit = limit;
      }
    }
    if (auto cursor = Get("cursor")) {
      std::int64_t value = 0;
      const std::string decoded = Base64UrlDecode(*cursor).value_or("");
      const bool ok = decoded.size() >= 2 && decoded.size() <= 20 &&
                      AllOf(decoded.substr(1), isdigit) && (decoded[0] == 's' || decoded[0] == 'o');
      if (ok) value = std::stoll(decoded.substr(1));
      const bool keyset = filter.order_column.empty() && !filter.order_result_path;
      if (!ok || (decoded[0] == 's') != keyset) {
        Bad("cursor", "is not a cursor this server issued for this order");
      } else if (keyset) {
        filter.before_seq = value;
      } else {
        filter.offset = value;
      }
    }
  }
};

}  // namespace

engine::FieldErrors ParseListQuery(const QueryParams& params, const jobs::KindRegistry& kinds,
                                   jobs::ListFilter& filter, bool& summary) {
  ListQuery q{params, filter, {}, {}};
  q.ReadSingles();
  q.ParseFields(kinds);
  q.ParseTimes();
  q.ParseRepeated(kinds);
  q.ParseOrder();
  q.ParsePage(summary);
  return std::move(q.errors);
}

std::optional<std::int64_t> DecodeSeqCursor(const std::string& cursor) {
  const std::string text = Base64UrlDecode(cursor).value_or("");
  if (text.size() < 2 || text.size() > 19 || text[0] != 's' || !AllOf(text.substr(1), isdigit)) {
    return std::nullopt;
  }
  return std::stoll(text.substr(1));
}

std::string NextCursor(const jobs::ListFilter& filter, const jobs::JobRecord& last, int limit) {
  // GCC 12 warns (-Wrestrict, falsely) on "s" + std::to_string(...); build it by appending.
  std::string text(1, filter.order_column.empty() && !filter.order_result_path ? 's' : 'o');
  text += std::to_string(text[0] == 's' ? last.seq : filter.offset + limit);
  return jobs::Base64Url(text);
}

}  // namespace cablessail::api
