// Every scenario key the loader accepts, from its settings schema (core/scenario/src/fields.cpp): what
// `jetsim keys` prints and docs/scenario-keys.md holds (generated; a test checks it is current).
#pragma once

#include <string>
#include <vector>

namespace jetsim::scenario {

struct KeyInfo {
  std::string path;           ///< "controller.weight_momentum"; items of arrays as "faults[].t_s"
  std::string type;           ///< "number", "integer", "boolean", "string", "[3 numbers]", "object", …
  std::string range;          ///< "≥ 0", "[1, 10000]", "ideal, engine", …
  std::string unit;           ///< "N/s", "-" (none), "" (not a quantity)
  std::string default_value;  ///< as JSON where it is a value ("10", "[0, 0, 5]"), else words ("required")
  std::string doc;            ///< one line
};

/// In file order.
std::vector<KeyInfo> scenarioKeys();

/// One line per key (`jetsim keys`).
std::string keysText();
/// docs/scenario-keys.md (`jetsim keys --markdown`): a table per top-level section.
std::string keysMarkdown();

}  // namespace jetsim::scenario
