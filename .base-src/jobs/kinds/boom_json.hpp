// JSON ↔ engine adapters shared by every kind that takes a boom, a tendon or a sweep range.
// A boom in a spec is a preset with overrides, or fully explicit; normalisation expands it into
// the explicit form (the preset name kept for provenance), so a spec's hash covers the numbers
// actually used, not a name whose meaning could change.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/fit/sampling.hpp"

namespace cablessail::jobs {

// Expands presets in spec[key] in place; errors name "/<key>/...".
void NormalizeBoomJson(nlohmann::json& boom, const std::string& path, engine::FieldErrors& errors);
// From a normalised boom.
engine::boom::BoomSpec BoomFromJson(const nlohmann::json& boom);
nlohmann::json BoomToJson(const engine::boom::BoomSpec& boom);

engine::boom::TendonSpec TendonFromJson(const nlohmann::json& tendon);
engine::boom::StaticsModel ModelFromJson(const nlohmann::json& name);

// Sample points of a normalised range {from, to, points, spacing, seed}; checks from <= to.
void ValidateRange(const nlohmann::json& range, const std::string& path,
                   engine::FieldErrors& errors);
std::vector<double> RangePoints(const nlohmann::json& range);

nlohmann::json Vec3ToJson(const Eigen::Vector3d& v);
Eigen::Vector3d Vec3FromJson(const nlohmann::json& j);
nlohmann::json VerdictToJson(const engine::Verdict& verdict);

// {"boom": [...], "section": [...], "material": [...]} with each preset's values and source.
nlohmann::json BoomPresetCategories();

}  // namespace cablessail::jobs
