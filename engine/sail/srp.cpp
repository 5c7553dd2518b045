#include "engine/sail/srp.hpp"

#include <cmath>

#include "engine/common/named_enum.hpp"

namespace cablessail::engine::sail {

namespace {
void CheckFraction(FieldErrors& errors, const char* path, double v) {
  if (!(v >= 0.0 && v <= 1.0)) errors.push_back({path, "must be in [0, 1]"});
}
}  // namespace

FieldErrors Film::Validate() const {
  FieldErrors errors;
  CheckFraction(errors, "/r", r);
  CheckFraction(errors, "/s", s);
  if (!(bf >= 0.0 && bf <= 1.0)) errors.push_back({"/bf", "must be in [0, 1]"});
  if (!(bb >= 0.0 && bb <= 1.0)) errors.push_back({"/bb", "must be in [0, 1]"});
  CheckFraction(errors, "/ef", ef);
  CheckFraction(errors, "/eb", eb);
  if (!(ef + eb > 0.0)) errors.push_back({"/eb", "ef + eb must be > 0"});
  return errors;
}

const std::vector<Film>& FilmPresets() {
  static const auto& films = *new const std::vector<Film>{
      {"nea_scout_cp1", 0.88, 0.89, 0.79, 0.67, 0.025, 0.27,
       "Thesis Table 2.6: NEA Scout sail, 2.5 um CP1 polyimide, 100 nm Al front, uncoated back "
       "(thesis ref. [27]); Fn = 1.794 P A at normal incidence."}};
  return films;
}

const Film* FindFilm(std::string_view name) {
  for (const auto& f : FilmPresets())
    if (f.name == name) return &f;
  return nullptr;
}

namespace {
constexpr NamedEnum<SrpModelKind, 3> kSrpModelNames({{{SrpModelKind::kIdeal, "ideal"},
                                                      {SrpModelKind::kSpecularDiffuse,
                                                       "specular_diffuse"},
                                                      {SrpModelKind::kOptical, "optical"}}});
static_assert(kSrpModelNames.IsDense());
}  // namespace

std::string_view SrpModelName(SrpModelKind kind) { return kSrpModelNames.Name(kind); }

double SrpModel::NormalCoefficient(double c) const {
  switch (kind) {
    case SrpModelKind::kIdeal:
      return eta * c * c;
    case SrpModelKind::kSpecularDiffuse:
      return (1.0 + rho_specular) * c * c + 2.0 / 3.0 * rho_diffuse * c;
    case SrpModelKind::kOptical: {
      const Film& f = film;
      return (1.0 + f.r * f.s) * c * c + f.bf * f.r * (1.0 - f.s) * c +
             (1.0 - f.r) * (f.ef * f.bf - f.eb * f.bb) / (f.ef + f.eb) * c;
    }
  }
  return 0.0;
}

double SrpModel::TransverseCoefficient(double c) const {
  if (!include_transverse_force) return 0.0;
  const double sn = std::sqrt(std::max(0.0, 1.0 - c * c));
  switch (kind) {
    case SrpModelKind::kIdeal:
      return 0.0;
    case SrpModelKind::kSpecularDiffuse:
      return (1.0 - rho_specular) * c * sn;
    case SrpModelKind::kOptical:
      return (1.0 - film.r * film.s) * c * sn;
  }
  return 0.0;
}

Eigen::Vector3d SrpModel::Force(const Eigen::Vector3d& area_vector,
                                const Eigen::Vector3d& sun) const {
  const double area = area_vector.norm();
  if (area == 0.0) return Eigen::Vector3d::Zero();
  return Force(Eigen::Vector3d(area_vector / area), area, sun);
}

Eigen::Vector3d SrpModel::Force(const Eigen::Vector3d& unit_normal, double area,
                                const Eigen::Vector3d& sun) const {
  if (area == 0.0) return Eigen::Vector3d::Zero();
  Eigen::Vector3d n = unit_normal;
  double c = n.dot(sun);
  if (c < 0.0) {  // lit from the back: same coefficients about -n
    n = -n;
    c = -c;
  }
  if (c == 0.0) return Eigen::Vector3d::Zero();
  c = std::min(c, 1.0);
  const double pa = PressurePa() * area;
  Eigen::Vector3d force = -pa * NormalCoefficient(c) * n;
  if (include_transverse_force && kind != SrpModelKind::kIdeal) {
    const Eigen::Vector3d inplane = sun - c * n;  // = sin a * t
    const double sn = inplane.norm();
    if (sn > 0.0) force -= pa * TransverseCoefficient(c) * (inplane / sn);
  }
  return force;
}

FieldErrors SrpModel::Validate() const {
  FieldErrors errors;
  if (!(distance_au >= kMinDistanceAu && distance_au <= kMaxDistanceAu))
    errors.push_back({"/distance_au", "must be in [0.01, 100] (P = P0 / d^2, a point-source sun)"});
  switch (kind) {
    case SrpModelKind::kIdeal:
      if (!(eta > 0.0 && eta <= 2.0)) errors.push_back({"/eta", "must be in (0, 2]"});
      break;
    case SrpModelKind::kSpecularDiffuse:
      CheckFraction(errors, "/rho_specular", rho_specular);
      CheckFraction(errors, "/rho_diffuse", rho_diffuse);
      if (rho_specular + rho_diffuse > 1.0)
        errors.push_back({"/rho_diffuse", "rho_specular + rho_diffuse must be <= 1"});
      break;
    case SrpModelKind::kOptical:
      AppendErrors(errors, "/film", film.Validate());
      break;
  }
  return errors;
}

Reflectances SpecularDiffuseFromFilm(double r, double s) { return {r * s, r * (1.0 - s)}; }

}  // namespace cablessail::engine::sail
