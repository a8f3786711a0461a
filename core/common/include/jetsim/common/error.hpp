// Errors raised at input boundaries (URDF, jets files, scenarios, HTTP bodies). The message always names
// where the problem is (file, element, key) and what was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace jetsim {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "where: what" — helper so that every boundary formats its messages the same way.
[[noreturn]] inline void throwInputError(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

}  // namespace jetsim
