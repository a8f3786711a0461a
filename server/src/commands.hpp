// Subcommands of the `jetsim` program. Each takes the arguments after its name and returns an exit code.
#pragma once

#include <string>
#include <vector>

namespace jetsim::cli {

int cmdModel(const std::vector<std::string>& args);
/// `jetsim run`: runs a scenario headless; 0 survived, 4 did not survive, 1 bad input.
int cmdRun(const std::vector<std::string>& args);

}  // namespace jetsim::cli
