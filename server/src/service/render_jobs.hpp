// On-demand frame renders (GET /api/frame.*) off the io thread: one worker thread renders the queued requests
// in order, each with the live renderer it was queued with (docs/server.md "Rendering"). Rendering blocks for
// tens of ms, so the io thread only queues and the worker answers.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "jetsim/render/live_renderer.hpp"

namespace jetsim::service {

struct LiveView;

/// How one render job ended.
struct RenderOutcome {
  enum class Kind {
    Rendered,        ///< `image` holds the encoded frame
    InvalidRequest,  ///< the renderer refused the request (InputError; `message` says why)
    Failed,          ///< the render threw anything else (`message`)
    Stopped,         ///< the jobs stopped before this one ran
  };
  Kind kind = Kind::Rendered;
  std::vector<std::uint8_t> image;
  std::string message;
};

class RenderJobs {
 public:
  /// Called once per job, on the worker thread.
  using Done = std::function<void(RenderOutcome)>;
  enum class Submitted { Queued, Full, Stopped };

  /// Starts the worker; at most `max_queued` jobs wait at a time.
  explicit RenderJobs(std::size_t max_queued);
  ~RenderJobs();
  RenderJobs(const RenderJobs&) = delete;
  RenderJobs& operator=(const RenderJobs&) = delete;

  /// Queues one render of `request` with `view`'s renderer (which the job keeps alive). `done` is called
  /// later only when the result is Queued; Full and Stopped leave the answer to the caller.
  Submitted submit(std::shared_ptr<LiveView> view, const render::FrameRequest& request, Done done);

  /// Stops the worker: the jobs still waiting end as Stopped, then the thread is joined. Idempotent.
  void stop();

 private:
  struct Job {
    std::shared_ptr<LiveView> view;
    render::FrameRequest request;
    Done done;
  };
  void work();

  const std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stop_ = false;
  std::thread worker_;  ///< last: started once the rest is built
};

}  // namespace jetsim::service
