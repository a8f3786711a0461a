#include "jetsim/common/validate.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "jetsim/common/error.hpp"

namespace jetsim {

std::string numberText(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

void requirePositive(const std::string& where, const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0)
    throwInputError(where,
                    std::string("field '") + field + "' = " + numberText(value) + ": expected a finite value > 0");
}

void requireNonNegative(const std::string& where, const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0)
    throwInputError(where,
                    std::string("field '") + field + "' = " + numberText(value) + ": expected a finite value >= 0");
}

bool convexWeights(const Eigen::Vector2d& w) {
  return w.allFinite() && w.minCoeff() >= 0.0 && std::abs(w.sum() - 1.0) <= 1e-9;
}

void requireConvexWeights(const std::string& where, const char* field, const Eigen::Vector2d& w) {
  if (!convexWeights(w))
    throwInputError(where, std::string("field '") + field + "' = [" + numberText(w[0]) + ", " + numberText(w[1]) +
                               "]: expected two finite weights >= 0 that sum to 1");
}

bool parseFiniteNumber(const std::string& text, double& out) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

}  // namespace jetsim
