// Administration from the shell, on the database file (a running server sees the changes):
//   cablessail token create --user U --project P --role reader|writer|admin [--db PATH]
//   cablessail token list [--project P] [--db PATH]
//   cablessail token revoke ID [--db PATH]
//   cablessail purge --older-than 90d [--keep-tagged] [--project P] [--dry-run] [--db PATH]
#pragma once

#include <string>
#include <vector>

namespace cablessail::server {

int TokenCommand(const std::vector<std::string>& args);
int PurgeCommand(const std::vector<std::string>& args);

// "90d", "12h", "30m", "45s" → seconds; -1 if malformed.
double ParseAge(const std::string& text);

}  // namespace cablessail::server
