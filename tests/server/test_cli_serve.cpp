// `jetsim serve` as a program: it refuses a public address without a token, prints its URL, serves, and on
// SIGTERM/SIGINT finishes the run's log.csv and summary.json and exits 0.
#include <gtest/gtest.h>

#include <signal.h>

#include <filesystem>
#include <fstream>

#include "client.hpp"
#include "process.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

TEST(ServeCli, RefusesAPublicAddressWithoutAToken) {
  ChildProcess p(binaryPath("jetsim"), {"serve", "--bind", "0.0.0.0", "--port", "0"}, {"JETSIM_TOKEN="});
  EXPECT_EQ(p.wait(30.0), 1) << p.output();
  EXPECT_NE(p.output().find("token"), std::string::npos) << p.output();
}

TEST(ServeCli, RejectsBadOptions) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"serve", "--speed", "fast"},
                                             {"serve", "--port", "70000"},
                                             {"serve", "--frobnicate"},
                                             {"serve", "--scenario", "/no/such/file.json", "--port", "0"}}) {
    ChildProcess p(binaryPath("jetsim"), args);
    EXPECT_EQ(p.wait(30.0), 1) << args[1] << ": " << p.output();
  }
}

TEST(ServeCli, ServesAndStopsCleanlyOnSignals) {
  for (int sig : {SIGTERM, SIGINT}) {
    const std::string runs = binaryPath("test-serve-cli-runs-" + std::to_string(sig));
    std::filesystem::remove_all(runs);
    ChildProcess p(
        binaryPath("jetsim"),
        {"serve", "--port", "0", "--speed", "max", "--runs-dir", runs, "--set", "duration_s=600", "--bind", "0.0.0.0"},
        {"JETSIM_TOKEN=env-token"});
    ASSERT_TRUE(p.waitForOutput("stop with Ctrl-C", 30.0)) << p.output();
    const unsigned short port = listeningPort(p.output());
    ASSERT_GT(port, 0) << p.output();
    ASSERT_TRUE(pollUntil([&] { return get(port, "/api/health").json().value("sim_time_s", 0.0) > 1.0; }, 30.0));
    EXPECT_EQ(post(port, "/api/sim", {{"action", "pause"}}).status, 401);  // the token came from JETSIM_TOKEN
    EXPECT_EQ(post(port, "/api/sim", {{"action", "pause"}}, {{"Authorization", "Bearer env-token"}}).status, 200);
    const double t = get(port, "/api/health").json()["sim_time_s"];
    p.signal(sig);
    EXPECT_EQ(p.wait(30.0), 0) << p.output();

    // one run directory with the complete log and the final summary
    std::vector<std::filesystem::path> dirs;
    for (const auto& e : std::filesystem::directory_iterator(runs)) dirs.push_back(e.path());
    ASSERT_EQ(dirs.size(), 1u);
    std::ifstream summary_file(dirs[0] / "summary.json");
    const json summary = json::parse(summary_file, nullptr, false);
    ASSERT_TRUE(summary.is_object());
    EXPECT_EQ(summary["scenario"], "hover-until-stopped");  // the default scenario
    EXPECT_NEAR(summary["sim_duration_s"].get<double>(), t, 1e-6);
    std::ifstream log(dirs[0] / "log.csv");
    std::string line;
    long lines = 0;
    while (std::getline(log, line)) ++lines;
    EXPECT_EQ(lines, std::lround(t * 100) + 1);  // header + one row per control step
  }
}
