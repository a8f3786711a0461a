// Checks for Settings::validate(): each throws InputError "where: field 'name' = value: expected …".
#pragma once

#include <string>

namespace jetsim {

/// A double printed with all its digits (17 significant), for error messages.
std::string numberText(double x);
/// Finite and > 0.
void requirePositive(const std::string& where, const char* field, double value);
/// Finite and ≥ 0.
void requireNonNegative(const std::string& where, const char* field, double value);

}  // namespace jetsim
