// Isotropic (or effective longitudinal) elastic material of a boom: Young's modulus E (Pa), shear
// modulus G (Pa), density rho (kg/m^3). For the IM7/977-2 laminate the longitudinal values
// (E = E11, G = G12) are used, as in the thesis (chapter 2, Table 2.4).
#pragma once

#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine::boom {

struct Material {
  std::string name;
  double youngs_modulus_pa = 0.0;
  double shear_modulus_pa = 0.0;
  double density_kg_m3 = 0.0;
  double poisson_ratio = 0.0;
  std::string source;  // provenance of the numbers

  // Paths relative to the material ("/youngs_modulus_pa": "must be > 0").
  FieldErrors Validate() const;
};

// Hexcel IM7/977-2 unitape prepreg: E11 173 GPa, G12 5.65 GPa, v12 0.34 (Table 2.4), rho 1780.
Material Im7_977_2();
// Polycarbonate: E 2.378 GPa, G 0.786 GPa, v 0.36, rho 1200 (Table 4.2).
Material Polycarbonate();
// C1095 steel: E 205 GPa, G 80.0 GPa, v 0.29, rho 7850 (Table 4.3).
Material C1095Steel();

// All named materials (for listing).
std::vector<Material> Materials();

}  // namespace cablessail::engine::boom
