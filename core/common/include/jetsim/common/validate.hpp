// Checks for Settings::validate(): each throws InputError "where: field 'name' = value: expected …".
#pragma once

#include <string>

#include <Eigen/Core>

namespace jetsim {

/// A double printed with all its digits (17 significant), for error messages.
std::string numberText(double x);
/// Parses the whole of `text` as a finite number (no trailing characters); false when it is not one.
bool parseFiniteNumber(const std::string& text, double& out);
/// Finite and > 0.
void requirePositive(const std::string& where, const char* field, double value);
/// Finite and ≥ 0.
void requireNonNegative(const std::string& where, const char* field, double value);
/// Two finite weights ≥ 0 that sum to 1 (within 1e-9): a point between two others, w_0 a + w_1 b.
bool convexWeights(const Eigen::Vector2d& w);
/// The same, or throws InputError naming `where` and `field`.
void requireConvexWeights(const std::string& where, const char* field, const Eigen::Vector2d& w);

}  // namespace jetsim
