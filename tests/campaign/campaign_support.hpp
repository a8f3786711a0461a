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

/// "paper_left_back_fault_seed3" for gtest's parameter names.
inline std::string campaignCaseName(const testing::TestParamInfo<CampaignCase>& info) {
  std::string name = info.param.scenario.substr(0, info.param.scenario.find('.'));
  for (char& c : name)
    if (c == '-') c = '_';
  return name + "_seed" + std::to_string(info.param.seed);
}

/// The scenario with seeds 1 to 10, but for those in `except`.
inline std::vector<CampaignCase> seedsOneToTen(const std::string& scenario, const std::vector<int>& except = {}) {
  std::vector<CampaignCase> out;
  for (int seed = 1; seed <= 10; ++seed) {
    bool skip = false;
    for (int e : except) skip = skip || e == seed;
    if (!skip) out.push_back({scenario, seed});
  }
  return out;
}

}  // namespace jetsim::test
