// Subcommands of the `jetsim` program. Each cmd_<name>.cpp registers itself with one static
// `CommandRegistration`; main.cpp dispatches on the first argument and prints the usage of every
// registered command (sorted by `order`). A command takes the arguments after its name and returns
// the process exit code; it throws InputError for bad input (main prints it and exits with 1).
#pragma once

#include <string>
#include <vector>

namespace jetsim::cli {

struct Command {
  std::string name;
  std::string usage;  ///< synopsis line(s) and a description, indented as in `jetsim help`
  int (*run)(const std::vector<std::string>& args) = nullptr;
  int order = 100;  ///< position in `jetsim help`
};

/// Every registered command (filled during static initialization).
std::vector<Command>& commands();

struct CommandRegistration {
  explicit CommandRegistration(Command command) { commands().push_back(std::move(command)); }
};

}  // namespace jetsim::cli
