// The renderer wired into `jetsim serve` (docs/server.md "Rendering"): GET /api/frame.png|jpg on demand, the
// MJPEG live stream /api/stream.mjpg (its rate is printed), the stream cap, bad parameters → 400 naming the
// field, and --no-render → 503. One real-time server process is shared by the tests of this suite.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>
#include <tuple>
#include <vector>

#include "client.hpp"
#include "process.hpp"
#include "test_support.hpp"

using namespace jetsim;
using namespace jetsim::test;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

std::unique_ptr<ChildProcess> startServer(const std::string& name, std::vector<std::string> extra = {}) {
  const std::string runs = binaryPath("test-render-routes-runs/" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(runs);
  std::vector<std::string> args = {"serve", "--port", "0", "--runs-dir", runs, "--set", "duration_s=600"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(binaryPath("jetsim"), args, std::vector<std::string>{"JETSIM_TOKEN="});
}

unsigned short waitForPort(const ChildProcess& p) {
  if (!p.waitForOutput("stop with Ctrl-C", 30.0)) return 0;
  return listeningPort(p.output());
}

std::uint32_t bigEndian32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

bool isPng(const std::string& s) {
  return s.size() > 24 && s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && s.compare(12, 4, "IHDR") == 0;
}

bool isJpeg(const std::string& s) {
  return s.size() > 4 && static_cast<unsigned char>(s[0]) == 0xFF && static_cast<unsigned char>(s[1]) == 0xD8 &&
         static_cast<unsigned char>(s[s.size() - 2]) == 0xFF && static_cast<unsigned char>(s[s.size() - 1]) == 0xD9;
}

json healthOf(unsigned short port) {
  return get(port, "/api/health").json();
}

void expectFieldError(const HttpResult& r, int status, const std::string& field, const std::string& what) {
  EXPECT_EQ(r.status, status) << what << ": " << r.body;
  const json body = r.json();
  ASSERT_TRUE(body.is_object() && body.contains("error")) << what << ": " << r.body;
  EXPECT_EQ(body["error"]["field"], field) << what << ": " << r.body;
  EXPECT_TRUE(body["error"]["code"].is_string() && !body["error"]["code"].get<std::string>().empty()) << what;
  EXPECT_TRUE(body["error"]["message"].is_string()) << what;
}

}  // namespace

class RenderRoutes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = startServer("shared").release();
    port_ = waitForPort(*server_);
  }
  static void TearDownTestSuite() {
    server_->signal(SIGTERM);
    EXPECT_EQ(server_->wait(30.0), 0) << server_->output();
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_GT(port_, 0) << (server_ ? server_->output() : ""); }

  static ChildProcess* server_;
  static unsigned short port_;
};

ChildProcess* RenderRoutes::server_ = nullptr;
unsigned short RenderRoutes::port_ = 0;

TEST_F(RenderRoutes, HealthSaysRenderingIsOn) {
  const json h = get(port_, "/api/health").json();
  EXPECT_EQ(h["render"], true) << h.dump();
  EXPECT_TRUE(h["render_stats"].is_object()) << h.dump();
}

TEST_F(RenderRoutes, FramePngHasTheRequestedSize) {
  for (const auto& [target, w, h] : std::vector<std::tuple<std::string, std::uint32_t, std::uint32_t>>{
           {"/api/frame.png", 640, 480}, {"/api/frame.png?width=400&height=300", 400, 300}}) {
    const HttpResult r = get(port_, target);
    ASSERT_EQ(r.status, 200) << target << ": " << r.body.substr(0, 300);
    EXPECT_EQ(r.header("Content-Type"), "image/png");
    ASSERT_TRUE(isPng(r.body)) << target;
    EXPECT_EQ(bigEndian32(r.body, 16), w) << target;
    EXPECT_EQ(bigEndian32(r.body, 20), h) << target;
  }
}

TEST_F(RenderRoutes, FrameJpgForEveryCamera) {
  const HttpResult r = get(port_, "/api/frame.jpg?width=320&height=240&camera=side");
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 300);
  EXPECT_EQ(r.header("Content-Type"), "image/jpeg");
  EXPECT_TRUE(isJpeg(r.body));
  for (const std::string camera : {"front", "top", "chase", "orbit:30,20", "orbit%3A-45%2C10%2C5"}) {
    const HttpResult c = get(port_, "/api/frame.jpg?width=160&height=120&camera=" + camera);
    EXPECT_EQ(c.status, 200) << camera << ": " << c.body.substr(0, 300);
    EXPECT_TRUE(isJpeg(c.body)) << camera;
  }
}

TEST_F(RenderRoutes, BadParametersAre400WithTheField) {
  expectFieldError(get(port_, "/api/frame.png?width=10"), 400, "width", "width=10");
  expectFieldError(get(port_, "/api/frame.png?width=abc"), 400, "width", "width=abc");
  expectFieldError(get(port_, "/api/frame.jpg?width=1921"), 400, "width", "width=1921");
  expectFieldError(get(port_, "/api/frame.jpg?height=-5"), 400, "height", "height=-5");
  expectFieldError(get(port_, "/api/frame.jpg?height=1081"), 400, "height", "height=1081");
  expectFieldError(get(port_, "/api/frame.jpg?camera=fisheye"), 400, "camera", "camera=fisheye");
  expectFieldError(get(port_, "/api/frame.png?camera=orbit:1"), 400, "camera", "camera=orbit:1");
  EXPECT_EQ(http(port_, "POST", "/api/frame.png", "{}").status, 405);
}

TEST_F(RenderRoutes, StreamSendsDistinctJpegPartsWithoutStallingTheServer) {
  // other requests while the stream runs: the io thread never waits for the stream
  std::atomic<bool> done{false};
  std::atomic<long> worst_health_ms{0}, health_requests{0};
  std::thread probe([&] {
    while (!done) {
      const auto t0 = Clock::now();
      const HttpResult h = get(port_, "/api/health");
      const long ms = static_cast<long>(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (h.status == 200) ++health_requests;
      worst_health_ms = std::max(worst_health_ms.load(), ms);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const MultipartResult r = getMultipart(port_, "/api/stream.mjpg", 100000, 6.0);
  done = true;
  probe.join();

  ASSERT_EQ(r.status, 200) << r.error << r.body;
  EXPECT_EQ(r.header("Content-Type").rfind("multipart/x-mixed-replace; boundary=", 0), 0u) << r.header("Content-Type");
  EXPECT_TRUE(r.error.empty()) << r.error;
  ASSERT_GE(r.parts.size(), 10u);
  std::size_t distinct = 0;
  for (std::size_t i = 0; i < r.parts.size(); ++i) {
    const auto& part = r.parts[i];
    EXPECT_EQ(part.header("Content-Type"), "image/jpeg") << i;
    EXPECT_TRUE(isJpeg(part.data)) << "part " << i;
    if (i > 0 && part.data != r.parts[i - 1].data) ++distinct;
  }
  EXPECT_GE(distinct, 1u) << "every part is the same image";

  // the rate over 5 s from the first part (the measured figure of the report)
  const auto from = r.parts.front().received;
  std::size_t in_window = 0;
  for (const auto& part : r.parts)
    if (part.received - from < std::chrono::seconds(5)) ++in_window;
  const double fps = static_cast<double>(in_window) / 5.0;
  std::printf(
      "[ stream   ] %zu parts in 5 s at 640x480: %.1f fps; first part %.0f ms after the head; "
      "%ld health requests meanwhile, worst %ld ms\n",
      in_window, fps, std::chrono::duration<double, std::milli>(r.parts.front().received - r.first_byte).count(),
      health_requests.load(), worst_health_ms.load());
  RecordProperty("stream_fps", std::to_string(fps));
  EXPECT_GE(in_window, 10u);
  EXPECT_GT(health_requests.load(), 10);
  EXPECT_LT(worst_health_ms.load(), 1000);
}

TEST_F(RenderRoutes, StreamsAreCappedAndADisconnectEndsOne) {
  constexpr int kCap = 8;
  // a stream of an earlier test gives its slot back once its part thread noticed the close (≤ 250 ms)
  ASSERT_TRUE(pollUntil([&] { return healthOf(port_)["render_stats"].value("streams", -1) == 0; }, 5.0));
  std::vector<std::thread> clients;
  std::atomic<int> served{0};
  for (int i = 0; i < kCap; ++i)
    clients.emplace_back([&] {
      const MultipartResult r = getMultipart(port_, "/api/stream.mjpg", 100000, 3.0);
      if (r.status == 200 && !r.parts.empty()) ++served;
    });
  ASSERT_TRUE(pollUntil([&] { return healthOf(port_)["render_stats"].value("streams", 0) == kCap; }, 10.0))
      << healthOf(port_).dump();
  const MultipartResult extra = getMultipart(port_, "/api/stream.mjpg", 1, 5.0);
  EXPECT_EQ(extra.status, 503) << extra.body;
  EXPECT_EQ(json::parse(extra.body, nullptr, false)["error"]["code"], "too_many_streams") << extra.body;
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(served.load(), kCap);
  // the clients closed their connections: their streams end and the slots come back
  EXPECT_TRUE(pollUntil([&] { return healthOf(port_)["render_stats"].value("streams", -1) == 0; }, 5.0))
      << healthOf(port_).dump();
  const MultipartResult again = getMultipart(port_, "/api/stream.mjpg", 2, 5.0);
  EXPECT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(again.parts.size(), 2u);
}

TEST(RenderRoutesOff, NoRenderAnswers503) {
  auto p = startServer("off", {"--no-render"});
  const unsigned short port = waitForPort(*p);
  ASSERT_GT(port, 0) << p->output();
  const json h = get(port, "/api/health").json();
  EXPECT_EQ(h["render"], false) << h.dump();
  for (const std::string target : {"/api/frame.png", "/api/frame.jpg?width=320&height=240"}) {
    const HttpResult r = get(port, target);
    EXPECT_EQ(r.status, 503) << target << ": " << r.body;
    EXPECT_EQ(r.json()["error"]["code"], "render_off") << r.body;
  }
  const MultipartResult s = getMultipart(port, "/api/stream.mjpg", 1, 5.0);
  EXPECT_EQ(s.status, 503) << s.body;
  // still validated first: a bad request is a 400 either way
  EXPECT_EQ(get(port, "/api/frame.png?width=1").status, 400);
  p->signal(SIGTERM);
  EXPECT_EQ(p->wait(30.0), 0) << p->output();
}

TEST(RenderRoutesStop, StopsCleanlyWithAStreamOpen) {
  auto p = startServer("stop");
  const unsigned short port = waitForPort(*p);
  ASSERT_GT(port, 0) << p->output();
  MultipartResult r;
  std::thread client([&] { r = getMultipart(port, "/api/stream.mjpg", 100000, 20.0); });
  ASSERT_TRUE(pollUntil([&] { return healthOf(port)["render_stats"].value("streams", 0) == 1; }, 10.0));
  // the first part is out before the stop (a wait on the count, not a sleep: a sanitizer build renders slowly)
  ASSERT_TRUE(pollUntil([&] { return healthOf(port)["render_stats"].value("stream_frames", 0) >= 1; }, 20.0));
  const auto t0 = Clock::now();
  p->signal(SIGTERM);
  EXPECT_EQ(p->wait(30.0), 0) << p->output();
  client.join();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);  // the stream did not hold it up
  EXPECT_EQ(r.status, 200);
  EXPECT_GE(r.parts.size(), 1u);
}
