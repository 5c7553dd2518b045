#include "engine/boom/material.hpp"

#include <cmath>

namespace cablessail::engine::boom {

FieldErrors Material::Validate() const {
  FieldErrors errors;
  auto positive = [&](double value, const char* path) {
    if (!std::isfinite(value) || value <= 0.0) errors.push_back({path, "must be > 0"});
  };
  positive(youngs_modulus_pa, "/youngs_modulus_pa");
  positive(shear_modulus_pa, "/shear_modulus_pa");
  if (!std::isfinite(density_kg_m3) || density_kg_m3 < 0.0)
    errors.push_back({"/density_kg_m3", "must be >= 0"});
  if (!std::isfinite(poisson_ratio) || poisson_ratio <= -1.0 || poisson_ratio >= 0.5)
    errors.push_back({"/poisson_ratio", "must be in (-1, 0.5)"});
  return errors;
}

Material Im7_977_2() {
  return {"im7_977_2",
          173e9,
          5.65e9,
          1780.0,
          0.34,
          "Hexcel IM7/977-2 unitape prepreg: E11 = 173 GPa, G12 = 5.65 GPa, v12 = 0.34 (thesis "
          "Table 2.4, after NASA [23]); density 1780 kg/m^3 (thesis ch. 2, ref [24]). Longitudinal "
          "values used for bending and torsion as in the thesis."};
}

Material Polycarbonate() {
  return {"polycarbonate",
          2.378e9,
          0.786e9,
          1200.0,
          0.36,
          "Polycarbonate: E = 2.378 GPa, v = 0.36, G = 0.786 GPa, rho = 1200 kg/m^3 (thesis Table "
          "4.2, refs [39, 40])."};
}

Material C1095Steel() {
  return {"c1095_steel",
          205e9,
          80.0e9,
          7850.0,
          0.29,
          "C1095 steel alloy: E = 205 GPa, v = 0.29, G = 80.0 GPa, rho = 7850 kg/m^3 (thesis Table "
          "4.3, ref [41])."};
}

std::vector<Material> Materials() { return {Im7_977_2(), Polycarbonate(), C1095Steel()}; }

}  // namespace cablessail::engine::boom
