// The specimen's measures of an oedometer test (report §4.2; Eqs. 6, 7), from the box side L [m],
// the height h between the base and the platen [m] and the normal forces of the specimen on the
// walls: what `crushlab oedometer` records (oedometer_records.hpp) at every record and at the
// end of every load step.
#pragma once
#include <cstddef>
#include <vector>

#include "core/vec3.hpp"

namespace crushlab {

// The normal force the specimen exerts on each wall, > 0 when it presses on it [N].
struct WallLoads {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0, base = 0, top = 0;
};

struct SpecimenStresses {
  double top = 0, bottom = 0;  // F_top / L², F_base / L²
  double z = 0;                // their mean
  double delta_z = 0;          // bottom − top
  double x = 0, y = 0;         // (F_min + F_max) / 2 over the side wall area h L
};
SpecimenStresses specimen_stresses(double L, double h, const WallLoads& f);

// e = L² h / V_s − 1 (V_s: the solid volume of the micrograins).
double specimen_void_ratio(double L, double h, double solid_volume);

// The void ratio in the measurement sphere of diameter h/2 at the specimen's centre (L/2, L/2, h/2).
double core_void_ratio(double L, double h, const std::vector<Vec3>& x, const std::vector<double>& r);

// broken / bonds (0 without bonds).
double broken_ratio(long broken, std::size_t bonds);

}  // namespace crushlab
