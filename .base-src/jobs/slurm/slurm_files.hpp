// The files the Slurm executor and its array tasks exchange through the shared directory:
//   <shared>/<submission>/task-<T>.json   the children array task T runs (written by the service)
//   <shared>/<submission>/results/<job id>.res   one per finished child (written by the task)
// A result file is written to a temporary name, fsynced and renamed, and starts with a header
// line "cablessail-result 1 <state> <payload bytes> <sha256 of payload>", so a file cut short
// (a full disk, a node lost mid-write, a writer that did not rename) is recognised and never
// ingested. The payload is the result JSON (state succeeded) or the problem JSON (failed).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jobs/core/kind.hpp"
#include "jobs/store/slurm_store.hpp"

namespace cablessail::jobs {

std::string TaskFileName(int task);
std::string ResultFileName(const std::string& job_id);

// Writes the task file atomically (tmp + fsync + rename).
void WriteTaskFile(const std::string& path, const std::vector<ChunkChild>& children);
std::vector<ChunkChild> ReadTaskFile(const std::string& path);

// Writes `r` to `path` atomically; throws std::runtime_error on an I/O error.
void WriteResultFile(const std::string& path, const ChildResult& r);
// The result if the file is complete and its checksum holds; nullopt if it is absent. A file that
// is present but invalid (truncated, bad header or checksum) also gives nullopt and sets `why`.
std::optional<ChildResult> ReadResultFile(const std::string& path, std::string* why = nullptr);

// `cablessail run-chunk DIR TASK`: runs every child of DIR/task-TASK.json that has no valid
// result file yet (a task Slurm requeued does not redo finished children) and writes their
// result files. Returns 0 when every child has a result file. The kinds' Run() is the same a
// local worker calls, with one mission memo per task, so results are the same to the bit.
int RunChunk(const std::string& dir, int task, const KindRegistry& kinds);

}  // namespace cablessail::jobs
