#include <algorithm>
#include <cmath>

#include "stability_case.h"

namespace rt::stability {

Interval wilson(uint64_t failures, uint64_t trials) {
  if (trials == 0) return {0.0, 1.0};
  constexpr double z = 1.959963984540054;
  const double n = double(trials), p = double(failures) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  // At 0 (or n) failures the bound is exactly 0 (or 1); rounding would leave a 1e-19 residue.
  return {failures == 0 ? 0.0 : std::max(0.0, centre - half),
          failures == trials ? 1.0 : std::min(1.0, centre + half)};
}

}  // namespace rt::stability
