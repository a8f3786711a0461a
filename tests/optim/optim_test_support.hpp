// Shared set-up of the optim tests: the reference-generator inputs of both robots, loaded once.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <random>

#include "jetsim/optim/reference_generator.hpp"
#include "test_support.hpp"

namespace jetsim::test {

/// Inputs of `jetsim refgen --robot scenarios/robots/jet-humanoid` (loaded once per binary).
inline const optim::ReferenceInputs& defaultInputs() {
  static const std::unique_ptr<optim::ReferenceInputs> in = std::make_unique<optim::ReferenceInputs>(
      optim::loadReferenceInputs(optim::referenceFilesInDirectory(sourcePath("scenarios/robots/jet-humanoid"))));
  return *in;
}

/// Same for the real iRonCub-Mk1_1 URDF in ../shared; nullptr when it is absent.
inline const optim::ReferenceInputs* realInputs() {
  static const std::unique_ptr<optim::ReferenceInputs> in = []() -> std::unique_ptr<optim::ReferenceInputs> {
    if (!sharedExists("models/iRonCub-Mk1_1/model.urdf")) return nullptr;
    optim::ReferenceFiles f = optim::referenceFilesInDirectory(sourcePath("scenarios/robots/iRonCub-Mk1_1"));
    f.urdf = sharedPath("models/iRonCub-Mk1_1/model.urdf");
    return std::make_unique<optim::ReferenceInputs>(optim::loadReferenceInputs(f));
  }();
  return in.get();
}

inline std::unique_ptr<optim::ReferenceProblem> makeProblem(const optim::ReferenceInputs& in, std::optional<int> failed,
                                                            const optim::ReferenceSettings& s = {}) {
  return std::make_unique<optim::ReferenceProblem>(in.model, in.config, failed, in.s0, in.T0, s);
}

/// The failure cases: none, then each jet.
inline std::vector<std::optional<int>> failureCases(const model::RobotModel& m) {
  std::vector<std::optional<int>> cases{std::nullopt};
  for (int k = 0; k < static_cast<int>(m.jets.size()); ++k) cases.emplace_back(k);
  return cases;
}

inline std::string caseName(const model::RobotModel& m, std::optional<int> failed) {
  return failed ? m.jets[*failed].name : std::string("none");
}

}  // namespace jetsim::test
