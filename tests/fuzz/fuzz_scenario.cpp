// libFuzzer target: the scenario loader with `--set` overrides (core/scenario parseScenario). The input's
// leading lines are overrides ("path.to.key=value"), the text from its first line starting with '{' the
// scenario; relative paths resolve from the project's scenarios/ directory. A bad input must give
// jetsim::InputError, and an accepted one must pass Scenario::validate().
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"

using jetsim::fuzz::finding;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const jetsim::fuzz::Split input =
      jetsim::fuzz::splitAtJson(std::string_view(reinterpret_cast<const char*>(data), size), 16);
  static const std::string base_dir = jetsim::fuzz::projectPath("scenarios");
  jetsim::scenario::Scenario sc;
  try {
    sc = jetsim::scenario::parseScenario(std::string(input.json), "fuzz.json", base_dir, input.lines);
  } catch (const jetsim::InputError&) {
    return 0;
  } catch (const std::exception& e) {
    finding(std::string("parseScenario threw something other than InputError: ") + e.what());
  }
  try {
    sc.validate();
  } catch (const std::exception& e) {
    finding(std::string("an accepted scenario fails validate(): ") + e.what());
  }
  if (!(sc.duration_s > 0.0) || sc.rates.physicsStepsPerControl() < 1) finding("accepted scenario out of range");
  for (std::size_t i = 1; i < sc.faults.size(); ++i)
    if (sc.faults[i].t < sc.faults[i - 1].t) finding("faults not sorted by time");
  return 0;
}
