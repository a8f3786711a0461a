#include "render_jobs.hpp"

#include <exception>
#include <utility>

#include "jetsim/common/error.hpp"
#include "sim_host.hpp"

namespace jetsim::service {

RenderJobs::RenderJobs(std::size_t max_queued) : max_queued_(max_queued) {
  worker_ = std::thread([this] { work(); });
}

RenderJobs::~RenderJobs() {
  stop();
}

void RenderJobs::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

RenderJobs::Submitted RenderJobs::submit(std::shared_ptr<LiveView> view, const render::FrameRequest& request,
                                         Done done) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return Submitted::Stopped;
    if (jobs_.size() >= max_queued_) return Submitted::Full;
    jobs_.push_back({std::move(view), request, std::move(done)});
  }
  cv_.notify_one();
  return Submitted::Queued;
}

void RenderJobs::work() {
  for (;;) {
    Job job;
    bool run = true;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      job = std::move(jobs_.front());
      jobs_.pop_front();
      run = !stop_;  // after stop() every waiting job is answered, none rendered
    }
    RenderOutcome outcome;
    if (!run) {
      outcome.kind = RenderOutcome::Kind::Stopped;
    } else {
      try {
        outcome.image = job.view->renderer->renderNow(job.request);
      } catch (const InputError& e) {
        outcome.kind = RenderOutcome::Kind::InvalidRequest;
        outcome.message = e.what();
      } catch (const std::exception& e) {
        outcome.kind = RenderOutcome::Kind::Failed;
        outcome.message = e.what();
      }
    }
    job.done(std::move(outcome));
  }
}

}  // namespace jetsim::service
