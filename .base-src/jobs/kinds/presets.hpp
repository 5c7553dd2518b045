// Named presets by category, as served at GET /v1/presets. Each kind adapter that expands presets
// registers its category here, so the list users see is the list the kinds accept.
#pragma once

#include <nlohmann/json.hpp>

namespace cablessail::jobs {

// {"categories": {"<category>": [{"name", "source", "value"}, ...]}}
nlohmann::json PresetsJson();

}  // namespace cablessail::jobs
