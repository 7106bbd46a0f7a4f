#include "afford/behaviours.hpp"

#include <cmath>
#include <stdexcept>

namespace afford {

const std::vector<Behaviour>& table_5_1() {
  // Table 5.1 of the thesis: wheel speeds (m/s), duration (80 ms steps), required displacements
  // d1 (longitudinal) and d2 (lateral, thesis sign: negative = to the left).
  static const std::vector<Behaviour> table = {
      {"turn-sharp-left", 0.06, 0.30, 30, 0.50, -0.33},  {"turn-left", 0.15, 0.30, 40, 0.47, -0.49},
      {"turn-smooth-left", 0.21, 0.30, 40, 0.72, -0.36}, {"move-forward", 0.25, 0.25, 40, 0.80, 0.00},
      {"turn-smooth-right", 0.30, 0.21, 40, 0.72, 0.36}, {"turn-right", 0.30, 0.15, 40, 0.47, 0.49},
      {"turn-sharp-right", 0.30, 0.06, 30, 0.50, 0.33},
  };
  return table;
}

const Behaviour& behaviour_named(const std::string& name) {
  std::string names;
  for (const Behaviour& b : table_5_1()) {
    if (b.name == name) return b;
    names += (names.empty() ? "" : ", ") + b.name;
  }
  throw std::invalid_argument("unknown behaviour '" + name + "': expected one of " + names);
}

bool SuccessCriterion::met(double longitudinal, double lateral) const {
  if (!(longitudinal >= min_longitudinal)) return false;
  if (min_lateral == 0.0) return true;
  return lateral * std::copysign(1.0, min_lateral) >= std::abs(min_lateral);
}

}  // namespace afford
