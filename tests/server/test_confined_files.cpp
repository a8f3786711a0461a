// Scenarios loaded through the service name files under its data roots only, and no error answer carries a
// byte of a file (docs/server.md "Security"): absolute paths elsewhere, ".." segments and symlinks out of a
// root are refused with the key path; files with secret-looking content inside a root fail without showing it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "jetsim/common/error.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr const char* kSecret = "SECRET-7f3a9c";

json hoverScenario() {
  std::ifstream in(sourcePath("scenarios/hover.json"));
  json j = json::parse(in);
  j["duration_s"] = 600;
  return j;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A data root with a copy of the default robot's files and, beside them, files with secret content.
struct DataRoot {
  fs::path dir;
  explicit DataRoot(const std::string& name) : dir(binaryPath("test-confined/" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "robot");
    for (const char* f : {"model.urdf", "jets.json", "joints.json", "initial_posture.json"})
      fs::copy_file(sourcePath(std::string("scenarios/robots/jet-humanoid/") + f), dir / "robot" / f);
    const std::string s = kSecret;
    write(dir / "secret/not-json.json", s + " is the password\n");
    write(dir / "secret/wrong-jets.json", R"({"jets": [{"name": ")" + s + R"(", "frame": ")" + s + R"(-frame"}]})");
    write(dir / "secret/robot.urdf", R"(<robot name=")" + s + R"("><link name=")" + s + R"(-link"/></robot>)");
    write(dir / "secret/not-xml.urdf", "<robot " + s + "\n");
    write(dir / "secret/posture.json", R"({"joint_positions_deg": {")" + s + R"(": 1}})");
    write(dir / "secret/joints.json", R"({"joints": [")" + s + R"("]})");
    write(dir / "secret/references.json", R"({"failed_jet": ")" + s +
                                              R"(", "joint_names": [], "joint_positions_rad": [], "rpy_rad": [0, 0, 0]})");
    write(dir / "secret/references-broken.json", "{\"failed_jet\": \"" + s + "\",\n  " + s + "}");
    fs::create_directory_symlink("/etc", dir / "escape");
  }
  ~DataRoot() { fs::remove_all(dir); }
  std::string path(const std::string& relative) const { return (dir / relative).string(); }
  json scenario() const {
    json j = hoverScenario();
    j["robot"] = {{"urdf", path("robot/model.urdf")},
                  {"jets", path("robot/jets.json")},
                  {"controlled_joints", path("robot/joints.json")}};
    j["initial_state"]["posture"] = path("robot/initial_posture.json");
    return j;
  }
};

/// Sets the value at a dotted key ("robot.jets", "references.post_fault") of a scenario.
json with(json scenario, const std::string& key, const json& value) {
  json* node = &scenario;
  std::size_t start = 0;
  for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1)
    node = &(*node)[key.substr(start, dot - start)];
  (*node)[key.substr(start)] = value;
  return scenario;
}

}  // namespace

TEST(ConfinedFiles, FilesOutsideTheDataRootsAreRefusedByKey) {
  const DataRoot root("outside");
  service::ServiceOptions o = serviceOptions("confined", kMaxSpeed);
  o.host.start_paused = true;
  o.api.data_roots = {root.dir.string()};
  service::Service s(o);
  const unsigned short port = s.port();
  const int run_before = get(port, "/api/session").json()["run_id"];

  struct Case {
    std::string key;
    json value;
  };
  const std::vector<Case> cases = {
      {"robot.jets", "/etc/shadow"},
      {"robot.jets", "/etc/passwd"},
      {"robot.jets", "/no/such/file.json"},  // the same answer: nothing is learnt of what exists elsewhere
      {"robot.urdf", "/proc/self/environ"},
      {"robot.controlled_joints", root.path("robot/../../../../../../etc/passwd")},
      {"robot.jets", "../../../../../../../../etc/passwd"},
      {"robot.jets", root.path("escape/passwd")},  // a symlink out of the root
      {"initial_state.posture", root.path("escape/hostname")},
      {"references.post_fault", json::array({"/etc/passwd"})},
      {"references.landing_after_fault", json::array({root.path("escape/passwd")})},
  };
  for (const Case& c : cases) {
    const std::string want_field = "scenario." + c.key + (c.value.is_array() ? "[0]" : "");
    const HttpResult r = post(port, "/api/session", {{"scenario", with(root.scenario(), c.key, c.value)}});
    EXPECT_EQ(r.status, 403) << c.key << " = " << c.value << ": " << r.body;
    EXPECT_EQ(r.json()["error"]["code"], "path_not_allowed") << c.key;
    EXPECT_EQ(r.json()["error"]["field"], want_field) << c.key;
    EXPECT_NE(r.json()["error"]["message"].get<std::string>().find(want_field), std::string::npos) << r.body;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << r.body;  // no line of /etc/passwd
  }
  // the WebSocket command follows the same rules
  WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  json command = {{"type", "command"}, {"command", "session"}, {"request_id", 3},
                  {"scenario", with(root.scenario(), "robot.jets", "/etc/shadow")}};
  ws.send(command.dump());
  ASSERT_TRUE(ws.waitFor([&](const auto&) { return !ws.ofType("error").empty(); }, 5.0));
  const json error = ws.ofType("error").front();
  EXPECT_EQ(error["status"], 403);
  EXPECT_EQ(error["error"]["code"], "path_not_allowed");
  EXPECT_EQ(error["error"]["field"], "scenario.robot.jets");
  EXPECT_EQ(get(port, "/api/session").json()["run_id"], run_before);  // nothing was loaded

  // inside the roots: the copy in the data root and the shipped files under the scenarios directory
  EXPECT_EQ(post(port, "/api/session", {{"scenario", root.scenario()}}).status, 200);
  EXPECT_EQ(post(port, "/api/session", {{"scenario", hoverScenario()}}).status, 200);
  EXPECT_EQ(post(port, "/api/session", {{"scenario", "hover"}}).status, 200);
  // a path that stays inside through ".." is fine; one that does not exist there is a plain 400
  EXPECT_EQ(post(port, "/api/session",
                 {{"scenario", with(root.scenario(), "robot.jets", root.path("secret/../robot/jets.json"))}})
                .status,
            200);
  const HttpResult missing =
      post(port, "/api/session", {{"scenario", with(root.scenario(), "robot.jets", root.path("robot/none.json"))}});
  EXPECT_EQ(missing.status, 400);
  EXPECT_NE(missing.body.find("file not found"), std::string::npos) << missing.body;
}

TEST(ConfinedFiles, ErrorsNeverShowBytesOfFiles) {
  const DataRoot root("secret");
  service::ServiceOptions o = serviceOptions("secret", kMaxSpeed);
  o.host.start_paused = true;
  o.api.data_roots = {root.dir.string()};
  service::Service s(o);
  const unsigned short port = s.port();
  struct Case {
    std::string key;
    json value;
    std::string shown;  ///< the key path the message names
  };
  const std::vector<Case> cases = {
      {"robot.jets", root.path("secret/not-json.json"), "robot.jets"},
      {"robot.jets", root.path("secret/wrong-jets.json"), "robot"},
      {"robot.urdf", root.path("secret/robot.urdf"), "robot"},
      {"robot.urdf", root.path("secret/not-xml.urdf"), "robot"},
      {"robot.controlled_joints", root.path("secret/not-json.json"), "robot.controlled_joints"},
      {"robot.controlled_joints", root.path("secret/joints.json"), "robot"},
      {"initial_state.posture", root.path("secret/posture.json"), "initial_state.posture"},
      {"initial_state.posture", root.path("secret/not-json.json"), "initial_state.posture"},
      {"references.post_fault", json::array({root.path("secret/references.json")}), "references.post_fault[0]"},
      {"references.post_fault", json::array({root.path("secret/references-broken.json")}),
       "references.post_fault[0]"},
      {"references.post_fault", json::array({root.path("secret/not-json.json")}), "references.post_fault[0]"},
  };
  WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  int id = 0;
  for (const Case& c : cases) {
    const json sc = with(root.scenario(), c.key, c.value);
    const HttpResult r = post(port, "/api/session", {{"scenario", sc}});
    EXPECT_EQ(r.status, 400) << c.value << ": " << r.body;
    EXPECT_EQ(r.json()["error"]["code"], "invalid_scenario") << c.value;
    EXPECT_EQ(r.body.find(kSecret), std::string::npos) << c.value << ": " << r.body;
    EXPECT_EQ(r.body.find(root.dir.string()), std::string::npos) << "the resolved path is shown: " << r.body;
    EXPECT_NE(r.body.find(c.shown), std::string::npos) << c.value << ": " << r.body;
    ws.send(json{{"type", "command"}, {"command", "session"}, {"request_id", ++id}, {"scenario", sc}}.dump());
  }
  ASSERT_TRUE(ws.waitFor([&](const auto&) { return ws.ofType("error").size() >= cases.size(); }, 10.0));
  for (const json& e : ws.ofType("error")) EXPECT_EQ(e.dump().find(kSecret), std::string::npos) << e.dump();
  // a JSON error says where
  const HttpResult parse = post(port, "/api/session",
                                {{"scenario", with(root.scenario(), "references.post_fault",
                                                   json::array({root.path("secret/references-broken.json")}))}});
  EXPECT_NE(parse.body.find("line 2"), std::string::npos) << parse.body;
  // the command line still reads its user's files and tells all
  try {
    session::Session session(scenario::parseScenario(
        with(root.scenario(), "initial_state.posture", root.path("secret/posture.json")).dump(), "cli",
        root.dir.string()));
    ADD_FAILURE() << "the secret posture was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(kSecret), std::string::npos) << e.what();
  }
}

TEST(ConfinedFiles, NamedScenarioFilesShowNoValues) {
  const DataRoot root("named");
  const fs::path dir = root.dir / "scenarios";
  fs::create_directories(dir);
  json bad = root.scenario();
  bad["duration_s"] = kSecret;
  write(dir / "bad-value.json", bad.dump());
  write(dir / "not-json.json", std::string("{\"name\": \"") + kSecret + "\",\n " + kSecret);
  write(dir / "outside.json", with(root.scenario(), "robot.jets", "/etc/passwd").dump());
  service::ServiceOptions o = serviceOptions("named", kMaxSpeed);
  o.host.start_paused = true;
  o.api.scenarios_dir = dir.string();
  o.api.data_roots = {root.dir.string()};
  service::Service s(o);
  const unsigned short port = s.port();
  const HttpResult list = get(port, "/api/scenarios");
  EXPECT_EQ(list.status, 200);
  EXPECT_EQ(list.body.find(kSecret), std::string::npos) << list.body;
  EXPECT_NE(list.body.find("line 2"), std::string::npos) << list.body;
  for (const char* name : {"bad-value", "not-json"}) {
    const HttpResult r = post(port, "/api/session", {{"scenario", name}});
    EXPECT_EQ(r.status, 400) << name;
    EXPECT_EQ(r.body.find(kSecret), std::string::npos) << name << ": " << r.body;
    EXPECT_EQ(r.body.find(dir.string()), std::string::npos) << r.body;
  }
  EXPECT_NE(post(port, "/api/session", {{"scenario", "bad-value"}}).body.find("duration_s"), std::string::npos);
  EXPECT_EQ(post(port, "/api/session", {{"scenario", "outside"}}).json()["error"]["code"], "path_not_allowed");
}
