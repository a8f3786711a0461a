// Checks for Settings::validate(): each throws InputError "where: field 'name' = value: expected …".
#pragma once

#include <string>

namespace jetsim {

/// A double printed with all its digits (17 significant), for error messages.
std::string numberText(double x);
/// Parses the whole of `text` as a finite number (no trailing characters); false when it is not one.
bool parseFiniteNumber(const std::string& text, double& out);
/// Finite and > 0.
void requirePositive(const std::string& where, const char* field, double value);
/// Finite and ≥ 0.
void requireNonNegative(const std::string& where, const char* field, double value);

}  // namespace jetsim
