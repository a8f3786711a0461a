// Shared by the campaign tests: one case per (scenario file, seed), named for gtest.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace jetsim::test {

struct CampaignCase {
  std::string scenario;  ///< file name under scenarios/
  int seed = 1;
};

/// "paper-left-back-fault.json seed 3" where gtest prints a parameter (instead of its bytes).
inline void PrintTo(const CampaignCase& c, std::ostream* os) {
  *os << c.scenario << " seed " << c.seed;
}

/// "paper_left_back_fault_seed3" for gtest's parameter names.
inline std::string campaignCaseName(const testing::TestParamInfo<CampaignCase>& info) {
  std::string name = info.param.scenario.substr(0, info.param.scenario.find('.'));
  for (char& c : name)
    if (c == '-') c = '_';
  return name + "_seed" + std::to_string(info.param.seed);
}

/// The scenario with test seeds first … first + n − 1 (docs/testing.md "Seeded acceptance tests").
inline std::vector<CampaignCase> testSeeds(const std::string& scenario, int first = 1001, int n = 10) {
  std::vector<CampaignCase> out;
  for (int seed = first; seed < first + n; ++seed) out.push_back({scenario, seed});
  return out;
}

}  // namespace jetsim::test
