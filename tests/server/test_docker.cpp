// docker/Dockerfile installs exactly the Debian packages scripts/setup.sh installs (JETSIM_PACKAGES).
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "test_support.hpp"

using namespace jetsim;

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> words(const std::string& text) {
  std::set<std::string> out;
  std::istringstream in(text);
  std::string w;
  while (in >> w) {
    if (w[0] == '#') {  // a comment runs to the end of its line
      std::string rest;
      std::getline(in, rest);
      continue;
    }
    out.insert(w);
  }
  return out;
}

/// The words of `JETSIM_PACKAGES=( ... )` in setup.sh.
std::set<std::string> setupPackages() {
  const std::string text = read(test::sourcePath("scripts/setup.sh"));
  const auto start = text.find("JETSIM_PACKAGES=(");
  if (start == std::string::npos) return {};
  const auto open = start + std::string("JETSIM_PACKAGES=(").size();
  return words(text.substr(open, text.find(')', open) - open));
}

/// The words of `ARG JETSIM_PACKAGES="..."` in the Dockerfile (line continuations removed).
std::set<std::string> dockerPackages() {
  const std::string text = read(test::sourcePath("docker/Dockerfile"));
  const std::string key = "ARG JETSIM_PACKAGES=\"";
  const auto start = text.find(key);
  if (start == std::string::npos) return {};
  const auto open = start + key.size();
  const auto close = text.find('"', open);
  if (close == std::string::npos) return {};
  std::set<std::string> out;
  for (const std::string& w : words(text.substr(open, close - open)))
    if (w != "\\") out.insert(w);
  return out;
}

}  // namespace

TEST(Docker, InstallsTheSamePackagesAsTheScripts) {
  const std::set<std::string> setup = setupPackages();
  const std::set<std::string> docker = dockerPackages();
  ASSERT_GT(setup.size(), 5u) << "JETSIM_PACKAGES not found in scripts/setup.sh";
  ASSERT_FALSE(docker.empty()) << "no 'ARG JETSIM_PACKAGES=\"...\"' in docker/Dockerfile";
  for (const std::string& p : setup) EXPECT_TRUE(docker.count(p)) << p << " is in setup.sh but not in the Dockerfile";
  for (const std::string& p : docker) EXPECT_TRUE(setup.count(p)) << p << " is in the Dockerfile but not in setup.sh";
}

TEST(Docker, BuildsOnDebian12AndServesWithATokenFromTheEnvironment) {
  const std::string text = read(test::sourcePath("docker/Dockerfile"));
  EXPECT_NE(text.find("FROM debian:12"), std::string::npos);
  EXPECT_NE(text.find("serve"), std::string::npos);
  EXPECT_NE(text.find("--bind"), std::string::npos);
  EXPECT_NE(text.find("0.0.0.0"), std::string::npos);
  EXPECT_NE(text.find("JETSIM_TOKEN"), std::string::npos);
  EXPECT_EQ(text.find("--token"), std::string::npos) << "the token must come from the environment, not the image";
}
