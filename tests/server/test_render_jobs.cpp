// On-demand frame renders off the io thread (server/src/service/render_jobs.hpp, docs/server.md "Rendering"):
// every queued job is answered exactly once and in order, a stop answers the waiting ones without rendering,
// and through the Api a full queue is 503 busy with Retry-After and a stopped one 503 shutting_down.
#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <vector>

#include "service/api.hpp"
#include "service/render_jobs.hpp"
#include "service/sim_host.hpp"
#include "service_fixture.hpp"

using namespace jetsim;
using namespace jetsim::service;
using nlohmann::json;

namespace {

std::unique_ptr<SimulationHost> renderingHost(const std::string& name) {
  const ServiceOptions o = test::serviceOptions(name, 1.0);
  HostSettings settings = o.host;
  settings.render = true;
  return std::make_unique<SimulationHost>(scenario::loadScenario(o.scenario_path, o.overrides), settings);
}

render::FrameRequest smallPng() {
  return render::parseFrameRequest("32", "24", "", render::FrameRequest::Format::Png);
}

HttpReply frameReply(Api& api) {
  HttpReply out;
  bool replied = false;
  api.handle({"GET", "/api/frame.png?width=32&height=24", "", "", ""}, [&](HttpReply r) {
    out = std::move(r);
    replied = true;
  });
  EXPECT_TRUE(replied);  // these answers come at once, on the calling thread
  return out;
}

}  // namespace

TEST(RenderJobs, EveryJobIsAnsweredOnceInOrderAndAStopAnswersTheWaitingOnes) {
  const auto host = renderingHost("render-jobs-order");
  ASSERT_TRUE(host->live()) << "rendering could not start";
  std::mutex mutex;
  std::vector<std::pair<int, RenderOutcome::Kind>> answers;
  {
    RenderJobs jobs(16);
    for (int i = 0; i < 6; ++i) {
      const RenderJobs::Submitted s = jobs.submit(host->live(), smallPng(), [&, i](RenderOutcome o) {
        EXPECT_TRUE(o.kind != RenderOutcome::Kind::Rendered || !o.image.empty());
        std::lock_guard<std::mutex> lock(mutex);
        answers.emplace_back(i, o.kind);
      });
      ASSERT_EQ(s, RenderJobs::Submitted::Queued) << i;
    }
    jobs.stop();  // some may have rendered; the rest end as Stopped, none is lost
    EXPECT_EQ(jobs.submit(host->live(), smallPng(), [](RenderOutcome) { ADD_FAILURE() << "answered after stop"; }),
              RenderJobs::Submitted::Stopped);
  }
  ASSERT_EQ(answers.size(), 6u);
  bool stopped = false;
  for (std::size_t i = 0; i < answers.size(); ++i) {
    EXPECT_EQ(answers[i].first, static_cast<int>(i));
    const RenderOutcome::Kind kind = answers[i].second;
    EXPECT_TRUE(kind == RenderOutcome::Kind::Rendered || kind == RenderOutcome::Kind::Stopped) << i;
    if (kind == RenderOutcome::Kind::Stopped) stopped = true;
    if (stopped) {
      EXPECT_EQ(kind, RenderOutcome::Kind::Stopped) << "a job rendered after the stop: " << i;
    }
  }
}

TEST(RenderJobs, AFullQueueRefusesWithoutAnswering) {
  const auto host = renderingHost("render-jobs-full");
  ASSERT_TRUE(host->live()) << "rendering could not start";
  RenderJobs jobs(0);
  EXPECT_EQ(jobs.submit(host->live(), smallPng(), [](RenderOutcome) { ADD_FAILURE() << "a refused job ran"; }),
            RenderJobs::Submitted::Full);
}

TEST(RenderJobs, ApiAnswersBusyAndShuttingDown) {
  const auto host = renderingHost("render-jobs-api");
  ASSERT_TRUE(host->live()) << "rendering could not start";
  ApiSettings settings;
  settings.max_queued_frames = 0;
  Api api(*host, settings);
  const HttpReply busy = frameReply(api);
  EXPECT_EQ(busy.status, 503);
  EXPECT_EQ(json::parse(busy.body), json::parse(R"({"error": {"code": "busy", "field": "",
    "message": "too many frame requests are waiting; try again"}})"));
  ASSERT_EQ(busy.headers.size(), 1u);
  EXPECT_EQ(busy.headers[0], (std::pair<std::string, std::string>("Retry-After", "1")));

  api.stop();
  const HttpReply stopping = frameReply(api);
  EXPECT_EQ(stopping.status, 503);
  EXPECT_EQ(stopping.body, R"({"error":{"code":"shutting_down","field":"","message":"the server is stopping"}})");
  EXPECT_TRUE(stopping.headers.empty());
}
