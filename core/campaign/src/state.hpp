// DIR/campaign.json: the campaign definition and every run's status (private to the campaign module).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jetsim/campaign/campaign.hpp"

namespace jetsim::campaign::detail {

inline constexpr const char* kStateFormat = "jetsim-campaign-state/1";

nlohmann::json definitionJson(const Campaign& campaign);
Campaign definitionFromJson(const nlohmann::json& j, const std::string& source);
nlohmann::json runJson(const Run& run, const RunOutcome& outcome);
Run runFromJson(const nlohmann::json& j);
RunOutcome outcomeFromJson(const nlohmann::json& j);

struct State {
  Campaign campaign;
  Shard shard;
  int total_runs = 0;
  std::vector<Run> runs;
  std::vector<RunOutcome> outcomes;
};
/// Reads DIR/campaign.json; throws InputError naming the file.
State readState(const std::string& dir);
std::string stateText(const Campaign& campaign, Shard shard, int total_runs, const std::vector<Run>& runs,
                      const std::vector<RunOutcome>& outcomes);

}  // namespace jetsim::campaign::detail
