// Internal to jobs/store/: the schema's versioned migrations (PRAGMA user_version).
#pragma once

#include "jobs/store/sqlite.hpp"

namespace cablessail::jobs {

// The version this build migrates every database to (the number of migrations).
int LatestMigration();
// Runs every migration past the database's version, one transaction each, and returns the
// version reached. Throws SqliteError for a database newer than this build.
int Migrate(Connection& db);

}  // namespace cablessail::jobs
