// The reduced paper campaign end to end (label long): `jetsim campaign scenarios/campaigns/smoke.json` —
// both fault cases × with/without references × seeds 1–2 on a 20 s timeline (fault at 15 s) — on two
// workers; the report (summary.md, index.html, aggregate.json/csv and the gnuplot figures) is produced,
// the figures are real PNG/SVG files of the expected size, and the statistics hold the paper's detection
// and shutdown times. A second invocation resumes: nothing is run again.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_support.hpp"

using namespace jetsim;
using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Width and height from a PNG's IHDR chunk (0, 0 when it is not a PNG).
std::pair<unsigned, unsigned> pngSize(const std::string& bytes) {
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return {0, 0};
  auto be32 = [&](std::size_t o) {
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[o + static_cast<std::size_t>(i)]);
    return v;
  };
  return {be32(16), be32(20)};
}

}  // namespace

TEST(SmokeCampaign, RunsAndReports) {
  const std::string out = test::binaryPath("test-smoke-campaign");
  fs::remove_all(out);
  const std::string camp = test::sourcePath("scenarios/campaigns/smoke.json");
  const test::CliRun r = test::runJetsim("campaign " + camp + " --out " + out + " --jobs 2");
  ASSERT_TRUE(WIFEXITED(r.status)) << r.out;
  ASSERT_EQ(WEXITSTATUS(r.status), 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("8 runs (0 already complete, 8 run now): 8 survived"));
  EXPECT_THAT(r.out, HasSubstr("8/8 runs"));  // the progress line (stderr is not a terminal here)

  const fs::path rep = fs::path(out) / "report";
  const json agg = json::parse(readText(rep / "aggregate.json"));
  EXPECT_TRUE(agg["figures_drawn"].get<bool>()) << agg["warnings"].dump() << "\n" << readText(rep / "gnuplot.log");
  ASSERT_EQ(agg["groups"].size(), 2u);
  for (const json& g : agg["groups"]) {
    ASSERT_EQ(g["variants"].size(), 2u) << g["group"];
    for (const json& v : g["variants"]) {
      EXPECT_EQ(v["complete"], 2);
      EXPECT_EQ(v["survived"], 2);
      EXPECT_EQ(v["detection_within_tolerance"], 2) << g["group"] << " " << v["variant"];
      EXPECT_NEAR(v["detection_latency_s"]["mean"].get<double>(), 0.30, 0.06);
      // The shutdown statistics are those of the runs' summaries (status 2 − fault time).
      double off_sum = 0.0, off_max = 0.0;
      int within = 0;
      for (int seed = 1; seed <= 2; ++seed) {
        const std::string run =
            g["group"].get<std::string>() + "--" + v["variant"].get<std::string>() + "--seed0" + std::to_string(seed);
        const json s = json::parse(readText(fs::path(out) / "runs" / run / "summary.json"));
        const double off = s["detection"][0]["off_latency_s"].get<double>();
        off_sum += off / 2.0;
        off_max = std::max(off_max, off);
        within += std::abs(off - 0.80) <= 0.10 + 1e-9;
      }
      EXPECT_NEAR(v["shutdown_s"]["mean"].get<double>(), off_sum, 1e-9);
      EXPECT_NEAR(v["shutdown_s"]["max"].get<double>(), off_max, 1e-9);
      EXPECT_EQ(v["shutdown_within_tolerance"], within);
    }
    ASSERT_EQ(g["figures"].size(), 4u);
    for (const json& f : g["figures"]) {
      const std::string base = f.get<std::string>();
      const std::string png = readText(rep / (base + ".png"));
      const auto [w, h] = pngSize(png);
      EXPECT_GE(w, 1000u) << base;
      EXPECT_GE(h, 450u) << base;
      EXPECT_GT(png.size(), 20000u) << base << ".png looks empty";
      const std::string svg = readText(rep / (base + ".svg"));
      EXPECT_THAT(svg, HasSubstr("<svg")) << base;
      EXPECT_GT(std::count(svg.begin(), svg.end(), '\n'), 200) << base << ".svg looks empty";
    }
  }
  const std::string md = readText(rep / "summary.md");
  EXPECT_THAT(md, HasSubstr("## Right arm jet fault"));
  EXPECT_THAT(md, HasSubstr("## Left back jet fault"));
  EXPECT_THAT(md, HasSubstr("right-arm-momentum.svg"));
  const std::string html = readText(rep / "index.html");
  EXPECT_THAT(html, HasSubstr("<img src=\"left-back-detection.svg\""));
  EXPECT_THAT(html, HasSubstr("<td>survival rate (95 % Wilson interval)</td><td>all flights completed</td>"
                              "<td>2/2 = 100 % [34, 100] %</td>"));
  // The thrust figure's script plots the four jets by name.
  const std::string gp = readText(rep / "figures.gp");
  for (const char* jet : {"l_arm_jet_turbine", "r_arm_jet_turbine", "chest_l_jet_turbine", "chest_r_jet_turbine"})
    EXPECT_THAT(gp, HasSubstr(jet));

  // Resume: complete → nothing runs again.
  const test::CliRun again = test::runJetsim("campaign " + camp + " --out " + out + " --jobs 2 --no-report");
  EXPECT_EQ(WEXITSTATUS(again.status), 0) << again.out;
  EXPECT_THAT(again.out, HasSubstr("8 runs (8 already complete, 0 run now)"));
}
