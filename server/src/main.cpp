// jetsim: one program, several subcommands.
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jetsim/common/error.hpp"

namespace {

void usage(std::ostream& out) {
  out << "usage: jetsim <command> [options]\n\n"
         "commands:\n"
         "  model URDF [--jets JETS.json] [--controlled JOINTS.json] [--posture POSTURE.json] [--json]\n"
         "        [--export-urdf OUT.urdf]\n"
         "      load a robot, lump it, print its summary (or JSON), optionally write the lumped URDF\n"
         "  run SCENARIO.json [--out DIR] [--seed N] [--set path.to.key=value]...\n"
         "      run a scenario headless as fast as possible; writes DIR/log.csv and DIR/summary.json\n"
         "      (DIR defaults to ./out; exit code 0 survived, 4 did not survive, 1 bad input)\n"
         "  help\n"
         "      this text\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? std::cerr : std::cout);
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  try {
    if (cmd == "model") return jetsim::cli::cmdModel(args);
    if (cmd == "run") return jetsim::cli::cmdRun(args);
    std::cerr << "jetsim: unknown command '" << cmd << "'\n\n";
    usage(std::cerr);
    return 2;
  } catch (const jetsim::InputError& e) {
    std::cerr << "jetsim " << cmd << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "jetsim " << cmd << ": internal error: " << e.what() << "\n";
    return 3;
  }
}
