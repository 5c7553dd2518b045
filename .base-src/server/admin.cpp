#include "server/admin.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <set>

#include "jobs/auth/auth.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::server {
namespace {

using jobs::Scope;

constexpr const char* kUsage =
    "usage: cablessail token create --user NAME --project P --role reader|writer|admin [--db F]\n"
    "       cablessail token list [--project P] [--db F]\n"
    "       cablessail token revoke TOKEN_ID [--db F]\n"
    "       cablessail purge --older-than 90d [--keep-tagged] [--project P] [--dry-run] [--db F]\n";

// --key value pairs, flags (no value) and positional words. Empty error on success.
struct Args {
  std::map<std::string, std::string> options;
  std::set<std::string> flags;
  std::vector<std::string> words;
  std::string error;
};

Args Parse(const std::vector<std::string>& in, const std::set<std::string>& valued,
           const std::set<std::string>& flags) {
  Args a;
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i].rfind("--", 0) != 0) {
      a.words.push_back(in[i]);
      continue;
    }
    const std::string key = in[i].substr(2);
    if (flags.count(key)) {
      a.flags.insert(key);
    } else if (valued.count(key) && i + 1 < in.size()) {
      a.options[key] = in[++i];
    } else {
      a.error = "unknown option or missing value: " + in[i];
    }
  }
  return a;
}

std::string Opt(const Args& a, const std::string& key, const std::string& fallback = "") {
  const auto it = a.options.find(key);
  return it == a.options.end() ? fallback : it->second;
}

int Fail(const std::string& message) {
  std::cerr << "cablessail: " << message << "\n" << kUsage;
  return 2;
}

std::string Rfc3339(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  const int ms = static_cast<int>((unix_s - static_cast<double>(t)) * 1000);
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, std::clamp(ms, 0, 999));
  return out;
}

// The CLI acts as the machine's operator; the audit trail records the Unix user.
std::string Operator() {
  const char* user = std::getenv("USER");
  return std::string("cli:") + (user && jobs::IsValidName(user) ? user : "unknown");
}

}  // namespace

double ParseAge(const std::string& text) {
  if (text.size() < 2) return -1;
  const char unit = text.back();
  const std::map<char, double> seconds = {{'d', 86400}, {'h', 3600}, {'m', 60}, {'s', 1}};
  if (!seconds.count(unit)) return -1;
  const std::string number = text.substr(0, text.size() - 1);
  if (number.empty() || number.size() > 6 ||
      number.find_first_not_of("0123456789") != std::string::npos) {
    return -1;
  }
  return std::stod(number) * seconds.at(unit);
}

int TokenCommand(const std::vector<std::string>& args) {
  if (args.empty()) return Fail("token needs create, list or revoke");
  const std::string verb = args[0];
  const Args a = Parse({args.begin() + 1, args.end()}, {"db", "user", "project", "role"}, {});
  if (!a.error.empty()) return Fail(a.error);
  try {
    jobs::Store store(Opt(a, "db", "cablessail.db"), {.read_connections = 1});
    if (verb == "create") {
      const std::string user = Opt(a, "user"), project = Opt(a, "project");
      const auto role = jobs::RoleFromString(Opt(a, "role"));
      if (!jobs::IsValidName(user)) return Fail("--user must be 1 to 64 of letters, digits, _ . -");
      if (!jobs::IsValidName(project)) {
        return Fail("--project must be 1 to 64 of letters, digits, _ . -");
      }
      if (!role) return Fail("--role must be reader, writer or admin");
      const auto token = jobs::MakeToken(user, project, *role);
      store.CreateToken(token.record, Operator());
      // The secret alone on stdout (for scripts); it is not stored and cannot be shown again.
      std::cout << token.secret << std::endl;
      std::cerr << "created " << token.record.id << " for " << user << " in project " << project
                << " as " << token.record.role << "; the token above is shown only once\n";
      return 0;
    }
    if (verb == "list") {
      const std::string project = Opt(a, "project");
      const auto tokens =
          store.ListTokens(project.empty() ? Scope::All() : Scope::Project(project));
      std::printf("%-18s %-16s %-16s %-7s %-25s %s\n", "ID", "USER", "PROJECT", "ROLE", "CREATED",
                  "REVOKED");
      for (const auto& t : tokens) {
        std::printf("%-18s %-16s %-16s %-7s %-25s %s\n", t.id.c_str(), t.user.c_str(),
                    t.project.c_str(), t.role.c_str(), t.created_at.c_str(),
                    t.revoked_at.value_or("-").c_str());
      }
      return 0;
    }
    if (verb == "revoke") {
      if (a.words.size() != 1) return Fail("token revoke needs one token id (see token list)");
      if (!store.RevokeToken(a.words[0], Scope::All(), Operator())) {
        std::cerr << "cablessail: no active token " << a.words[0] << "\n";
        return 1;
      }
      std::cerr << "revoked " << a.words[0] << "\n";
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "cablessail token: " << e.what() << "\n";
    return 1;
  }
  return Fail("unknown token command '" + verb + "'");
}

int PurgeCommand(const std::vector<std::string>& args) {
  const Args a = Parse(args, {"db", "older-than", "project"}, {"keep-tagged", "dry-run"});
  if (!a.error.empty()) return Fail(a.error);
  if (!a.words.empty()) return Fail("unexpected argument '" + a.words[0] + "'");
  const double age_s = ParseAge(Opt(a, "older-than"));
  if (age_s < 0) return Fail("--older-than must be a number and d, h, m or s (90d)");
  const std::string project = Opt(a, "project");
  if (!project.empty() && !jobs::IsValidName(project)) return Fail("--project is not a valid name");
  try {
    jobs::Store store(Opt(a, "db", "cablessail.db"), {.read_connections = 1});
    jobs::PurgeOptions o;
    o.finished_before = Rfc3339(jobs::UnixNow() - age_s);
    o.keep_tagged = a.flags.count("keep-tagged") > 0;
    o.scope = project.empty() ? Scope::All() : Scope::Project(project);
    o.dry_run = a.flags.count("dry-run") > 0;
    o.actor = Operator();
    const auto ids = store.Purge(o);
    std::cout << (o.dry_run ? "would purge " : "purged ") << ids.size()
              << " finished job(s) finished before " << o.finished_before << "\n";
    for (const auto& id : ids) std::cout << id << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cablessail purge: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace cablessail::server
