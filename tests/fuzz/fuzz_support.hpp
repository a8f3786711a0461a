// Helpers shared by the fuzz targets: a per-process scratch directory for the loaders that take paths, the
// split of an input into leading lines and a JSON part, and the abort that makes libFuzzer keep the input.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace jetsim::fuzz {

/// Path of a file of the shipped project tree.
inline std::string projectPath(const std::string& relative) {
  return std::string(JETSIM_SOURCE_DIR) + "/" + relative;
}

/// Reports a broken contract (an exception other than InputError, an inconsistent result) and aborts, so
/// that libFuzzer saves the input as a crash.
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "jetsim fuzz finding: %s\n", what.c_str());
  std::abort();
}

/// A directory of its own for this process (under $TMPDIR), removed at a normal exit.
inline const std::filesystem::path& scratchDir() {
  // never destroyed, so that the exit handler still has it
  static const std::filesystem::path* dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "jetsim-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) finding("cannot create a scratch directory");
    return new std::filesystem::path(pattern);
  }();
  static const bool registered = std::atexit([] {
                                   std::error_code ec;
                                   std::filesystem::remove_all(*dir, ec);
                                 }) == 0;
  (void)registered;
  return *dir;
}

/// Writes `bytes` to `name` in the scratch directory and returns its path.
inline std::string writeScratch(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = scratchDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) finding("cannot write " + path.string());
  return path.string();
}

/// An input split at its first line that starts with '{': the lines before it and the text from it on
/// (empty when there is no such line).
struct Split {
  std::vector<std::string> lines;
  std::string_view json;
  bool has_json = false;
};

inline Split splitAtJson(std::string_view input, std::size_t max_lines) {
  Split out;
  std::size_t pos = 0;
  while (pos < input.size()) {
    if (input[pos] == '{') {
      out.json = input.substr(pos);
      out.has_json = true;
      return out;
    }
    const std::size_t end = input.find('\n', pos);
    const std::string_view line = input.substr(pos, end == std::string_view::npos ? std::string_view::npos : end - pos);
    if (out.lines.size() < max_lines) out.lines.emplace_back(line);
    if (end == std::string_view::npos) break;
    pos = end + 1;
  }
  return out;
}

}  // namespace jetsim::fuzz
