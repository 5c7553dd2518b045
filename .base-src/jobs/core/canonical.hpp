// Canonical serialisation and hashing, so two runs of the same normalised spec are comparable.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace cablessail::jobs {

// Compact JSON with object keys sorted (nlohmann's default map keeps them sorted) and numbers by
// value: integral doubles up to 2^53 as integers (2.0, 1e0 → 2; -0.0 → 0), others in shortest
// round-trip form. Equal values give equal bytes, whoever wrote the JSON.
std::string CanonicalJson(const nlohmann::json& value);
// The value CanonicalJson prints.
nlohmann::json CanonicalValue(const nlohmann::json& value);

// SHA-256 (FIPS 180-4) of bytes, as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);

// sha256(kind + "\n" + canonical(spec)): the spec_hash of a job.
std::string SpecHash(std::string_view kind, const nlohmann::json& normalized_spec);
// The same from the spec's canonical text (when it is at hand already).
std::string SpecHashOfCanonical(std::string_view kind, std::string_view canonical_spec);

}  // namespace cablessail::jobs
