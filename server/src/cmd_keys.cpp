// `jetsim keys [--markdown]`: every scenario key with its type, range, unit, default and meaning, from the
// loader's settings schema (docs/scenario-keys.md is this command's --markdown output).
#include <iostream>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/scenario/keys.hpp"

namespace jetsim::cli {

namespace {

int cmdKeys(const std::vector<std::string>& args) {
  bool markdown = false;
  for (const std::string& a : args) {
    if (a == "--markdown")
      markdown = true;
    else
      throwInputError("jetsim keys", "unknown option '" + a + "' (expected --markdown)");
  }
  std::cout << (markdown ? scenario::keysMarkdown() : scenario::keysText());
  return 0;
}

const CommandRegistration kRegistration{
    {"keys",
     "  keys [--markdown]\n"
     "      every scenario key with its type, range, unit, default and meaning (--markdown: docs/scenario-keys.md)\n",
     cmdKeys, 25}};

}  // namespace

}  // namespace jetsim::cli
