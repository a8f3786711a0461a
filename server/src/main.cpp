// jetsim: one program, several subcommands (each registered by its cmd_<name>.cpp, see commands.hpp).
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jetsim/common/error.hpp"

namespace jetsim::cli {

std::vector<Command>& commands() {
  static std::vector<Command> registry;
  return registry;
}

}  // namespace jetsim::cli

namespace {

void usage(std::ostream& out) {
  std::vector<jetsim::cli::Command> sorted = jetsim::cli::commands();
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  out << "usage: jetsim <command> [options]\n\ncommands:\n";
  for (const auto& c : sorted) out << c.usage;
  out << "  help\n      this text\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? std::cerr : std::cout);
    return args.empty() ? 2 : 0;
  }
  const std::string name = args[0];
  args.erase(args.begin());
  const auto& registry = jetsim::cli::commands();
  const auto it = std::find_if(registry.begin(), registry.end(), [&](const auto& c) { return c.name == name; });
  if (it == registry.end()) {
    std::cerr << "jetsim: unknown command '" << name << "'\n\n";
    usage(std::cerr);
    return 2;
  }
  try {
    return it->run(args);
  } catch (const jetsim::InputError& e) {
    std::cerr << "jetsim " << name << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "jetsim " << name << ": internal error: " << e.what() << "\n";
    return 3;
  }
}
