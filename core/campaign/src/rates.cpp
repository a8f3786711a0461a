#include "jetsim/campaign/rates.hpp"

#include <algorithm>
#include <cmath>

namespace jetsim::campaign {

Rate wilson(long k, long n, double z) {
  Rate r;
  r.k = k;
  r.n = n;
  if (n <= 0) return r;
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  r.p = p;
  r.lo = k <= 0 ? 0.0 : std::clamp(centre - half, 0.0, 1.0);  // the edges exactly (rounding leaves 1 − 1e-16)
  r.hi = k >= n ? 1.0 : std::clamp(centre + half, 0.0, 1.0);
  return r;
}

}  // namespace jetsim::campaign
