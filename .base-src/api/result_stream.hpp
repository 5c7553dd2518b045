// GET /v1/jobs/{id}/result for a result kept in an artifact file: streamed from the file in
// slices, never read whole into memory (a result may be tens of megabytes).
#pragma once

#include <string>

#include "jobs/store/result_artifacts.hpp"

namespace httplib {
struct Response;
}  // namespace httplib

namespace cablessail::api {

// Sets `res` to stream the artifact (Content-Length known, so httplib also serves Range requests
// from it). False when the file is missing or its size is not the stored one; `res` is untouched.
bool StreamArtifact(const jobs::ResultArtifacts& artifacts, const jobs::ArtifactRef& ref,
                    httplib::Response& res);

}  // namespace cablessail::api
