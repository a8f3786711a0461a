// Shared by the report tests: a campaign directory with every run planned and none run (runCampaign with
// max_runs = 0 writes campaign.json), into which a test writes its own summaries and logs.
#pragma once

#include <filesystem>
#include <string>

#include "jetsim/campaign/campaign.hpp"
#include "test_support.hpp"

namespace jetsim::test {

/// `campaign_json` (as if read from `file_name`) planned at the build directory's `name`, emptied first.
inline std::string plannedCampaign(const char* campaign_json, const std::string& file_name, const std::string& name) {
  const std::string out = binaryPath(name);
  std::filesystem::remove_all(out);
  campaign::RunnerOptions o;
  o.jobs = 1;
  o.progress = false;
  o.max_runs = 0;
  campaign::runCampaign(campaign::parseCampaign(campaign_json, file_name, sourcePath("")), out, o);
  return out;
}

}  // namespace jetsim::test
