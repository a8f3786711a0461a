// The live view for the service: the simulation publishes telemetry frames without ever waiting, a render
// thread of its own (with its own OSMesa context) draws the newest one at a target rate and keeps the
// latest encoded JPEG (and optionally PNG) with a sequence number, and other threads can ask for a frame of
// any size and camera on demand. The service wires GET /api/frame.png|jpg and the MJPEG stream on this
// (render/README.md, "LiveRenderer").
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/render/renderer.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/telemetry/frame.hpp"

namespace jetsim::render {

struct LiveSettings {
  int width = 640, height = 480;  ///< stream frame size
  double fps = 15.0;              ///< stream rate cap [frames/s] (a frame is drawn only for new telemetry)
  std::string camera = "chase";   ///< stream camera (parseCamera syntax)
  int jpeg_quality = 80;
  bool encode_png = false;  ///< also keep a PNG of every stream frame (≈12 ms more per frame at 640×480)
  SceneOptions scene;
  RenderSettings render;
};

/// One encoded stream frame. Immutable once published; share it freely.
struct EncodedFrame {
  std::uint64_t sequence = 0;  ///< 1, 2, 3, … per stream frame
  double t = 0.0;              ///< simulation time of the telemetry frame drawn [s]
  int width = 0, height = 0;
  std::vector<std::uint8_t> jpeg;
  std::vector<std::uint8_t> png;  ///< empty unless LiveSettings::encode_png
};

/// An on-demand frame.
struct FrameRequest {
  enum class Format { Png, Jpeg };
  int width = 640, height = 480;
  std::string camera = "chase";
  Format format = Format::Jpeg;
  int quality = 85;  ///< JPEG quality
  /// A recorded frame to draw instead of the latest telemetry (a replayed run: no trail, no truth outline; the
  /// live stream's trail is untouched). It must belong to the renderer's robot.
  std::shared_ptr<const telemetry::TelemetryFrame> frame;
};

/// Builds a FrameRequest from HTTP query values (empty string: default). Throws InputError with the
/// parameter name for a bad width/height (16–4096) or camera.
FrameRequest parseFrameRequest(const std::string& width, const std::string& height, const std::string& camera,
                               FrameRequest::Format format);

class LiveRenderer {
 public:
  /// Starts the render thread. The model must outlive the renderer. Throws InputError for bad settings.
  explicit LiveRenderer(const model::RobotModel& model, LiveSettings settings = {});
  ~LiveRenderer();  ///< stops and joins the thread
  LiveRenderer(const LiveRenderer&) = delete;
  LiveRenderer& operator=(const LiveRenderer&) = delete;

  /// Sim side: hands over the newest frame. Never blocks: if the render thread is copying the previous
  /// frame at that instant, this frame is skipped (counted in Stats::skipped); the next one goes through.
  void publish(const telemetry::TelemetryFrame& frame);

  /// Scenario name for the overlay, injected faults for the truth outline; safe from any thread.
  void setScenarioName(const std::string& name);
  void setFaults(const std::vector<FaultMark>& faults);
  void addFault(const FaultMark& fault);
  /// Starts over (new run): drops the trail, the faults and the last frame; the sequence keeps counting.
  void reset();
  /// Changes the stream camera (parseCamera syntax); throws InputError.
  void setStreamCamera(const std::string& camera);

  /// Latest stream frame, nullptr before the first one.
  std::shared_ptr<const EncodedFrame> latest() const;
  /// Blocks until a stream frame with sequence > `after` exists (returns it) or `timeout` passes / the
  /// renderer stops (returns nullptr). For MJPEG: loop on waitNext(last->sequence, …).
  std::shared_ptr<const EncodedFrame> waitNext(std::uint64_t after, std::chrono::milliseconds timeout) const;

  /// Renders the latest telemetry (or the robot at rest before any) at the request's size and camera on
  /// the render thread and returns the encoded bytes. Throws InputError for a bad request.
  std::vector<std::uint8_t> renderNow(const FrameRequest& request);
  /// Same without encoding (tests, tools).
  Image renderImage(const FrameRequest& request);

  struct Stats {
    std::uint64_t published = 0, skipped = 0, stream_frames = 0, on_demand = 0;
    double last_render_ms = 0.0, last_encode_ms = 0.0;
    std::string renderer;  ///< GL renderer string
  };
  Stats stats() const;

 private:
  struct Request {
    FrameRequest request;
    CameraSpec camera;
    bool encode = true;
    std::promise<std::vector<std::uint8_t>> bytes;
    std::promise<Image> image;
  };
  void loop();
  telemetry::TelemetryFrame restFrame() const;

  const model::RobotModel& model_;
  LiveSettings settings_;

  // sim → render hand-over
  std::mutex frame_mutex_;
  telemetry::TelemetryFrame pending_;
  std::atomic<bool> has_pending_{false};
  std::atomic<std::uint64_t> published_{0}, skipped_{0};

  // everything else the thread and the callers share
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;         // render thread: new frame, request, stop
  mutable std::condition_variable frame_ready_;  // stream readers
  std::deque<std::shared_ptr<Request>> requests_;
  std::shared_ptr<const EncodedFrame> latest_;
  CameraSpec stream_camera_;
  std::string scenario_name_;
  std::vector<FaultMark> faults_;
  bool faults_changed_ = false, reset_requested_ = false, stop_ = false;
  Stats stats_;
  std::thread thread_;
};

}  // namespace jetsim::render
