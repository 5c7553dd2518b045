// The command-line client: `cablessail submit|get|list|result|cancel|watch` against a server.
// Exit codes as `cablessail run`: 0 done, 1 the job (or the server) failed, 2 the request was
// refused (usage error or a 4xx problem).
#pragma once

#include <string>
#include <vector>

namespace cablessail::server {

// True when `command` is one of the client's commands.
bool IsClientCommand(const std::string& command);
// Runs a client command with its arguments; returns the process exit code.
int RunClient(const std::string& command, const std::vector<std::string>& args);
std::string ClientUsage();

}  // namespace cablessail::server
