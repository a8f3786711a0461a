// REST round trips for every endpoint against an in-process server over loopback.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;

namespace {

class Rest : public ::testing::Test {
 protected:
  void SetUp() override {
    service::ServiceOptions o = serviceOptions("rest", kMaxSpeed);
    o.host.start_paused = true;  // each test drives time explicitly
    service_ = std::make_unique<service::Service>(o);
    port_ = service_->port();
  }
  json step(int n) {
    const HttpResult r = post(port_, "/api/sim", {{"action", "step"}, {"steps", n}});
    EXPECT_EQ(r.status, 200) << r.body;
    return r.json();
  }
  std::unique_ptr<service::Service> service_;
  unsigned short port_ = 0;
};

}  // namespace

TEST_F(Rest, HealthAndState) {
  const json h = health(port_);
  ASSERT_TRUE(h.is_object());
  EXPECT_EQ(h["status"], "ok");
  EXPECT_EQ(h["running"], false);  // started paused
  EXPECT_EQ(h["speed"], "max");
  EXPECT_DOUBLE_EQ(h["sim_time_s"].get<double>(), 0.0);

  step(3);
  const HttpResult r = get(port_, "/api/state");
  ASSERT_EQ(r.status, 200);
  const json s = r.json();
  EXPECT_EQ(s["type"], "telemetry");
  EXPECT_EQ(s["version"], 1);
  EXPECT_NEAR(s["t_s"].get<double>(), 0.02, 1e-9);  // the third tick read the state at t = 0.02 s
  ASSERT_EQ(s["jets"].size(), 4u);
  EXPECT_EQ(s["jets"][1]["name"], "r_arm_jet_turbine");
  EXPECT_GT(s["jets"][1]["thrust_N"].get<double>(), 10.0);  // hovering: every jet pushes
  EXPECT_EQ(s["com_m"].size(), 3u);
  EXPECT_GT(s["com_m"][2].get<double>(), 4.0);  // the base starts at 5 m
  EXPECT_EQ(s["joint_positions_rad"].size(), service_->host().run()->joint_names.size());
  EXPECT_TRUE(s["qp"]["status"].is_number_integer());
}

TEST_F(Rest, ScenariosAndSessions) {
  const json list = get(port_, "/api/scenarios").json();
  std::vector<std::string> names;
  for (const json& s : list["scenarios"]) names.push_back(s["name"]);
  EXPECT_NE(std::find(names.begin(), names.end(), "hover"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "paper-right-arm-fault"), names.end());
  EXPECT_EQ(list["current"], "hover");

  const json before = get(port_, "/api/session").json();
  EXPECT_EQ(before["scenario"], "hover");
  EXPECT_EQ(before["jets"].size(), 4u);

  HttpResult r = post(port_, "/api/session", {{"scenario", "paper-right-arm-fault"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.json()["run"]["scenario"], "paper-right-arm-fault");
  EXPECT_GT(r.json()["run"]["run_id"].get<int>(), before["run_id"].get<int>());
  EXPECT_EQ(get(port_, "/api/session").json()["scenario"], "paper-right-arm-fault");
  // the scenario's own fault is on the timeline
  const json faults = get(port_, "/api/faults").json()["faults"];
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0]["source"], "scenario");
  EXPECT_EQ(faults[0]["jet_name"], "r_arm_jet_turbine");

  // inline scenario: the hover file with another name and duration
  std::ifstream in(sourcePath("scenarios/hover.json"));
  json inline_scenario = json::parse(in);
  inline_scenario["name"] = "inline-hover";
  inline_scenario["duration_s"] = 2;
  r = post(port_, "/api/session", {{"scenario", inline_scenario}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.json()["run"]["scenario"], "inline-hover");

  inline_scenario["duration_s"] = -1;
  r = post(port_, "/api/session", {{"scenario", inline_scenario}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.json()["error"]["code"], "invalid_scenario");
  EXPECT_NE(r.json()["error"]["message"].get<std::string>().find("duration_s"), std::string::npos);
  r = post(port_, "/api/session", {{"scenario", "no-such-scenario"}});
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(get(port_, "/api/session").json()["scenario"], "inline-hover");  // failed loads change nothing
}

TEST_F(Rest, SimPauseStepResumeSpeedReset) {
  json r = step(10);
  EXPECT_NEAR(r["sim_time_s"].get<double>(), 0.10, 1e-9);
  EXPECT_EQ(r["paused"], true);
  EXPECT_NEAR(simTime(port_), 0.10, 1e-9);

  HttpResult h = post(port_, "/api/sim", {{"action", "resume"}, {"speed", 2}});
  ASSERT_EQ(h.status, 200) << h.body;
  EXPECT_EQ(h.json()["running"], true);
  EXPECT_EQ(health(port_)["speed"], 2.0);
  ASSERT_TRUE(waitForSimTimeAdvancing(port_, 0.3));

  h = post(port_, "/api/sim", {{"action", "pause"}});
  ASSERT_EQ(h.status, 200);
  const double paused_at = h.json()["sim_time_s"];
  EXPECT_EQ(health(port_)["running"], false);
  step(1);
  EXPECT_NEAR(simTime(port_), paused_at + 0.01, 1e-9);

  const int run_before = health(port_)["run_id"];
  h = post(port_, "/api/sim", {{"action", "reset"}});
  ASSERT_EQ(h.status, 200) << h.body;
  EXPECT_EQ(h.json()["run_id"], run_before + 1);
  EXPECT_DOUBLE_EQ(simTime(port_), 0.0);
}

TEST_F(Rest, JetsFaultsAndTrajectory) {
  step(2);
  const json jets = get(port_, "/api/jets").json();
  ASSERT_EQ(jets["jets"].size(), 4u);
  EXPECT_EQ(jets["jets"][1]["name"], "r_arm_jet_turbine");
  EXPECT_DOUBLE_EQ(jets["jets"][1]["max_thrust_N"].get<double>(), 160.0);
  EXPECT_DOUBLE_EQ(jets["jets"][2]["max_thrust_N"].get<double>(), 220.0);
  EXPECT_EQ(jets["jets"][1]["status_name"], "healthy");
  EXPECT_GT(jets["jets"][1]["thrust_N"].get<double>(), 10.0);

  HttpResult r = post(port_, "/api/faults", {{"jet", "l_arm_jet_turbine"}, {"kind", "partial"}, {"fraction", 0.8}});
  ASSERT_EQ(r.status, 201) << r.body;
  const int id = r.json()["id"];
  EXPECT_EQ(r.json()["state"], "queued");
  r = post(port_, "/api/faults", {{"jet", 0}, {"kind", "clear"}, {"at_s", 1.0}});
  ASSERT_EQ(r.status, 201);
  EXPECT_EQ(r.json()["state"], "scheduled");

  step(1);  // the next physics step applies the queued fault
  json faults = get(port_, "/api/faults").json()["faults"];
  ASSERT_EQ(faults.size(), 2u);
  EXPECT_EQ(faults[0]["id"], id);
  EXPECT_EQ(faults[0]["state"], "applied");
  EXPECT_NEAR(faults[0]["applied_t_s"].get<double>(), 0.02, 1e-9);
  EXPECT_GE(faults[0]["apply_latency_ms"].get<double>(), 0.0);
  EXPECT_EQ(faults[1]["state"], "scheduled");
  step(100);  // past at_s = 1.0
  faults = get(port_, "/api/faults").json()["faults"];
  EXPECT_EQ(faults[1]["state"], "applied");
  EXPECT_NEAR(faults[1]["applied_t_s"].get<double>(), 1.0, 1e-9);

  r = post(port_, "/api/trajectory", {{"maneuver", "up"}, {"duration_s", 1.0}});
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_GT(r.json()["id"].get<int>(), id);
  r = post(port_, "/api/trajectory", {{"maneuver", "land"}, {"duration_s", 0.5}});  // the land button
  ASSERT_EQ(r.status, 202) << r.body;
  r = post(port_, "/api/trajectory", json::parse(R"({"waypoints": [{"t_s": 2, "com_m": [0, 0, 6], "yaw_deg": 0}]})"));
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_EQ(r.json()["waypoints"], 1);
}

TEST_F(Rest, RunFilesAndOpenApi) {
  step(50);
  HttpResult r = get(port_, "/api/runs/current/log.csv");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("Content-Type").rfind("text/csv", 0), 0u);
  EXPECT_EQ(r.body.rfind("t_s,thrust_N_1,thrust_rate_cmd_Nps_1", 0), 0u);
  EXPECT_EQ(r.body.back(), '\n');  // only complete rows
  const long rows = std::count(r.body.begin(), r.body.end(), '\n') - 1;
  EXPECT_GE(rows, 0);
  EXPECT_LE(rows, 50);

  r = get(port_, "/api/runs/current/summary.json");  // written when a step request completes
  ASSERT_EQ(r.status, 200);
  const json summary = r.json();
  EXPECT_EQ(summary["scenario"], "hover");
  EXPECT_NEAR(summary["sim_duration_s"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(summary["qp"]["solves"], 50);

  // after the run's files are finished (a reset closes them) the whole log is there
  const std::string log_path = service_->host().run()->log_path;
  ASSERT_EQ(post(port_, "/api/sim", {{"action", "reset"}}).status, 200);
  std::ifstream log(log_path);
  std::string line;
  long lines = 0;
  while (std::getline(log, line)) ++lines;
  EXPECT_EQ(lines, 51);

  const json api = get(port_, "/api/openapi.json").json();
  EXPECT_EQ(api["openapi"].get<std::string>().rfind("3.", 0), 0u);
  for (const char* path : {"/api/health", "/api/state", "/api/scenarios", "/api/session", "/api/sim", "/api/jets",
                           "/api/faults", "/api/trajectory", "/api/runs/current/log.csv",
                           "/api/runs/current/summary.json", "/api/runs/current/history", "/api/openapi.json"})
    EXPECT_TRUE(api["paths"].contains(path)) << path;
}

// The plotted values of the run's last seconds (docs/server.md "History"): one row per frame in the window,
// the newest being the state's frame, thinned evenly to at most 2000 rows; a bad window is a 400.
TEST_F(Rest, HistoryHoldsTheLastSecondsOfTheRun) {
  step(250);
  json h = get(port_, "/api/runs/current/history?seconds=1").json();
  const json state = get(port_, "/api/state").json();
  EXPECT_EQ(h["run_id"], state["run_id"]);
  ASSERT_EQ(h["jets"], 4);
  ASSERT_EQ(h["columns"].size(), 4u * 4u + 5u);
  EXPECT_EQ(h["columns"][0], "thrust_N_1");
  EXPECT_EQ(h["columns"][16], "linear_momentum_error");
  const json& t = h["t_s"];
  ASSERT_EQ(t.size(), 101u);  // [t − 1, t] at 100 Hz
  EXPECT_NEAR(t.back().get<double>(), state["t_s"].get<double>(), 1e-9);
  EXPECT_NEAR(t.back().get<double>() - t.front().get<double>(), 1.0, 1e-9);
  ASSERT_EQ(h["rows"].size(), t.size());
  for (const json& row : h["rows"]) ASSERT_EQ(row.size(), h["columns"].size());
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(h["rows"].back()[k].get<double>(), state["jets"][k]["thrust_N"].get<double>(), 1e-6);
    EXPECT_EQ(h["rows"].back()[12 + k].get<int>(), state["jets"][k]["status"].get<int>());
  }
  EXPECT_NEAR(h["rows"].back()[16].get<double>(), state["errors"]["linear_momentum"].get<double>(), 1e-6);

  step(4000);  // 4251 frames: the history keeps them all (60 s) and answers at most 2000 rows
  h = get(port_, "/api/runs/current/history?seconds=60").json();
  const double t_now = get(port_, "/api/state").json()["t_s"].get<double>();
  const json& u = h["t_s"];
  ASSERT_EQ(u.size(), 1417u);  // every third of the 4251 frames from t = 0, the newest kept
  EXPECT_NEAR(u.back().get<double>(), t_now, 1e-9);
  EXPECT_NEAR(u.front().get<double>(), t_now - 1416 * 0.03, 1e-9);
  for (std::size_t i = 1; i < u.size(); ++i) ASSERT_NEAR(u[i].get<double>() - u[i - 1].get<double>(), 0.03, 1e-9);

  for (const char* bad : {"0", "61", "x", "", "nan", "1e400"}) {
    const HttpResult r = get(port_, std::string("/api/runs/current/history?seconds=") + bad);
    EXPECT_EQ(r.status, 400) << bad << ": " << r.body;
    EXPECT_EQ(r.json()["error"]["field"], "seconds") << bad;
  }
}

// A service run's log is bounded (docs/server.md "Open-ended runs"): past its cap it goes on in a fresh
// log.csv and the part before is kept as log.1.csv.
TEST(RestLogCap, TheRunsLogRotatesAtItsCap) {
  service::ServiceOptions o = serviceOptions("rest-log-cap", kMaxSpeed);
  o.host.start_paused = true;
  o.host.log_cap_bytes = 64 * 1024;
  service::Service service(o);
  const HttpResult r = post(service.port(), "/api/sim", {{"action", "step"}, {"steps", 1500}});
  ASSERT_EQ(r.status, 200) << r.body;
  const std::string dir = service.host().run()->run_dir;
  ASSERT_TRUE(std::filesystem::exists(dir + "/log.1.csv"));
  EXPECT_LE(std::filesystem::file_size(dir + "/log.1.csv"), 64u * 1024u + 16u * 2048u);
  EXPECT_LE(std::filesystem::file_size(dir + "/log.csv"), 64u * 1024u + 16u * 2048u);
}

TEST_F(Rest, StaticFilesStayInTheWebRoot) {
  HttpResult r = get(port_, "/");
  ASSERT_EQ(r.status, 200);  // no web root: the built-in page
  EXPECT_NE(r.body.find("/api/openapi.json"), std::string::npos);
  EXPECT_EQ(get(port_, "/app.js").status, 404);
}

TEST(RestWebRoot, ServesFilesFromTheWebRootOnly) {
  const std::string root = binaryPath("test-server-web");
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root + "/css");
  std::ofstream(root + "/index.html") << "<html>dashboard</html>";
  std::ofstream(root + "/css/site.css") << "body {}";
  std::ofstream(binaryPath("test-server-secret.txt")) << "secret";
  service::ServiceOptions o = serviceOptions("webroot", kMaxSpeed);
  o.host.start_paused = true;
  o.api.web_root = root;
  service::Service s(o);
  HttpResult r = get(s.port(), "/");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "<html>dashboard</html>");
  EXPECT_EQ(r.header("Content-Type").rfind("text/html", 0), 0u);
  r = get(s.port(), "/css/site.css");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "body {}");
  EXPECT_EQ(get(s.port(), "/../test-server-secret.txt").status, 403);
  EXPECT_EQ(get(s.port(), "/css/%2e%2e/%2e%2e/test-server-secret.txt").status, 403);
  EXPECT_EQ(get(s.port(), "/missing.html").status, 404);
}
