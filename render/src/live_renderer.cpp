#include "jetsim/render/live_renderer.hpp"

#include <iostream>

#include "jetsim/common/error.hpp"

namespace jetsim::render {

namespace {

using Clock = std::chrono::steady_clock;

int parseDimension(const std::string& value, const char* name, int fallback) {
  if (value.empty()) return fallback;
  if (value.size() > 5 || value.find_first_not_of("0123456789") != std::string::npos)
    throwInputError(std::string("query parameter ") + name, "expected a whole number of pixels, got '" + value + "'");
  return std::stoi(value);
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

FrameRequest parseFrameRequest(const std::string& width, const std::string& height, const std::string& camera,
                               FrameRequest::Format format) {
  FrameRequest r;
  r.format = format;
  r.width = parseDimension(width, "width", r.width);
  r.height = parseDimension(height, "height", r.height);
  checkRenderSize(r.width, r.height, "query parameters width/height");
  if (!camera.empty()) {
    parseCamera(camera);  // validates; throws InputError naming the camera
    r.camera = camera;
  }
  return r;
}

LiveRenderer::LiveRenderer(const model::RobotModel& model, LiveSettings settings)
    : model_(model), settings_(std::move(settings)) {
  checkRenderSize(settings_.width, settings_.height, "live renderer");
  if (!(settings_.fps > 0.0 && settings_.fps <= 120.0))
    throwInputError("live renderer", "fps must be within (0, 120], got " + std::to_string(settings_.fps));
  stream_camera_ = parseCamera(settings_.camera);
  scenario_name_ = settings_.scene.scenario_name;
  thread_ = std::thread([this] { loop(); });
}

LiveRenderer::~LiveRenderer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  frame_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void LiveRenderer::publish(const telemetry::TelemetryFrame& frame) {
  if (!frame_mutex_.try_lock()) {
    skipped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  pending_ = frame;
  has_pending_.store(true, std::memory_order_release);
  frame_mutex_.unlock();
  published_.fetch_add(1, std::memory_order_relaxed);
  wake_.notify_one();
}

void LiveRenderer::setScenarioName(const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  scenario_name_ = name;
  faults_changed_ = true;
}

void LiveRenderer::setFaults(const std::vector<FaultMark>& faults) {
  std::lock_guard<std::mutex> lock(mutex_);
  faults_ = faults;
  faults_changed_ = true;
}

void LiveRenderer::addFault(const FaultMark& fault) {
  std::lock_guard<std::mutex> lock(mutex_);
  faults_.push_back(fault);
  faults_changed_ = true;
}

void LiveRenderer::reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  faults_.clear();
  faults_changed_ = true;
  reset_requested_ = true;
}

void LiveRenderer::setStreamCamera(const std::string& camera) {
  const CameraSpec spec = parseCamera(camera);
  std::lock_guard<std::mutex> lock(mutex_);
  stream_camera_ = spec;
}

std::shared_ptr<const EncodedFrame> LiveRenderer::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::shared_ptr<const EncodedFrame> LiveRenderer::waitNext(std::uint64_t after,
                                                           std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  frame_ready_.wait_for(lock, timeout, [&] { return stop_ || (latest_ && latest_->sequence > after); });
  if (latest_ && latest_->sequence > after) return latest_;
  return nullptr;
}

std::vector<std::uint8_t> LiveRenderer::renderNow(const FrameRequest& request) {
  auto r = std::make_shared<Request>();
  r->request = request;
  checkRenderSize(request.width, request.height, "frame request");
  r->camera = parseCamera(request.camera);
  r->encode = true;
  std::future<std::vector<std::uint8_t>> result = r->bytes.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) throw std::runtime_error("live renderer: stopped");
    requests_.push_back(r);
  }
  wake_.notify_one();
  return result.get();
}

Image LiveRenderer::renderImage(const FrameRequest& request) {
  auto r = std::make_shared<Request>();
  r->request = request;
  checkRenderSize(request.width, request.height, "frame request");
  r->camera = parseCamera(request.camera);
  r->encode = false;
  std::future<Image> result = r->image.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) throw std::runtime_error("live renderer: stopped");
    requests_.push_back(r);
  }
  wake_.notify_one();
  return result.get();
}

LiveRenderer::Stats LiveRenderer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Stats s = stats_;
  s.published = published_.load();
  s.skipped = skipped_.load();
  return s;
}

telemetry::TelemetryFrame LiveRenderer::restFrame() const {
  telemetry::TelemetryFrame f;
  const int K = static_cast<int>(model_.jets.size());
  f.base_position = Vec3(0.0, 0.0, 1.0);
  f.joint_positions = Eigen::VectorXd::Zero(model_.dofs());
  f.thrust_N = Eigen::VectorXd::Zero(K);
  f.thrust_true_N = Eigen::VectorXd::Zero(K);
  f.status = Eigen::VectorXi::Zero(K);
  f.com = Vec3::Constant(std::nan(""));
  f.com_ref = Vec3::Constant(std::nan(""));
  return f;
}

void LiveRenderer::loop() {
  // Everything GL lives on this thread: one context, one builder.
  std::unique_ptr<Renderer> renderer;
  std::string init_error;
  try {
    renderer = std::make_unique<Renderer>(settings_.render);
  } catch (const std::exception& e) {
    init_error = e.what();
    std::cerr << "live renderer: " << init_error << "\n";
  }
  SceneBuilder builder(model_, settings_.scene);
  std::unique_ptr<SceneBuilder> replay_builder;  // made at the first replayed frame
  Scene scene;
  Image image;
  telemetry::TelemetryFrame current = restFrame();
  bool have_frame = false;
  std::uint64_t sequence = 0;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / settings_.fps));
  Clock::time_point next_time = Clock::now();

  auto takeFrame = [&] {
    if (!has_pending_.load(std::memory_order_acquire)) return;
    std::lock_guard<std::mutex> lock(frame_mutex_);
    current = pending_;
    has_pending_.store(false, std::memory_order_relaxed);
    have_frame = true;
  };

  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (faults_changed_) {
      builder.setFaults(faults_);
      builder.options().scenario_name = scenario_name_;
      faults_changed_ = false;
    }
    if (reset_requested_) {
      builder.clearTrail();
      current = restFrame();
      have_frame = false;
      reset_requested_ = false;
    }
    if (!requests_.empty()) {
      std::shared_ptr<Request> r = requests_.front();
      requests_.pop_front();
      ++stats_.on_demand;  // counted before the result is delivered, so a caller that got it sees the count
      lock.unlock();
      takeFrame();
      try {
        if (!renderer) throw std::runtime_error("live renderer: " + init_error);
        if (r->request.frame) {  // a replayed run's frame: its own builder, so the live trail stays as it is
          if (!replay_builder) replay_builder = std::make_unique<SceneBuilder>(model_, settings_.scene);
          replay_builder->clearTrail();
          replay_builder->build(*r->request.frame, scene);
        } else {
          builder.build(current, scene);
        }
        const Camera cam = makeCamera(r->camera, scene.focus, scene.heading_rad);
        renderer->render(scene, cam, r->request.width, r->request.height, image);
        if (r->encode) {
          r->bytes.set_value(r->request.format == FrameRequest::Format::Png ? encodePng(image)
                                                                            : encodeJpeg(image, r->request.quality));
        } else {
          r->image.set_value(image);
        }
      } catch (...) {
        if (r->encode)
          r->bytes.set_exception(std::current_exception());
        else
          r->image.set_exception(std::current_exception());
      }
      lock.lock();
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (!has_pending_.load(std::memory_order_acquire) || now < next_time || !renderer) {
      wake_.wait_until(lock, has_pending_.load() && renderer ? next_time : now + std::chrono::milliseconds(50));
      continue;
    }
    // A stream frame from the newest telemetry.
    const CameraSpec camera = stream_camera_;
    lock.unlock();
    takeFrame();
    auto frame = std::make_shared<EncodedFrame>();
    double render_ms = 0.0, encode_ms = 0.0;
    try {
      const Clock::time_point t0 = Clock::now();
      builder.build(current, scene);
      renderer->render(scene, makeCamera(camera, scene.focus, scene.heading_rad), settings_.width, settings_.height,
                       image);
      render_ms = msSince(t0);
      const Clock::time_point t1 = Clock::now();
      frame->jpeg = encodeJpeg(image, settings_.jpeg_quality);
      if (settings_.encode_png) frame->png = encodePng(image);
      encode_ms = msSince(t1);
    } catch (const std::exception& e) {
      std::cerr << "live renderer: " << e.what() << "\n";
      frame.reset();
    }
    lock.lock();
    next_time = std::max(next_time + period, now);
    if (!frame) continue;
    frame->sequence = ++sequence;
    frame->t = current.t;
    frame->width = settings_.width;
    frame->height = settings_.height;
    latest_ = std::move(frame);
    ++stats_.stream_frames;
    stats_.last_render_ms = render_ms;
    stats_.last_encode_ms = encode_ms;
    stats_.renderer = renderer->info();
    frame_ready_.notify_all();
  }
  // Fail the requests still queued.
  for (const auto& r : requests_) {
    const auto error = std::make_exception_ptr(std::runtime_error("live renderer: stopped"));
    if (r->encode)
      r->bytes.set_exception(error);
    else
      r->image.set_exception(error);
  }
  requests_.clear();
  (void)have_frame;
}

}  // namespace jetsim::render
