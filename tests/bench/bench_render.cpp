// Renderer benchmarks: one frame of the hovering robot (scene build + OSMesa render) at 640×480 and
// 1280×720, the scene build alone, JPEG/PNG encoding, and video speed (frames rendered and piped to the
// ffmpeg encoder per second). For "one core" numbers run with LP_NUM_THREADS=1 taskset -c 0.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <filesystem>

#include "jetsim/render/camera.hpp"
#include "jetsim/render/image.hpp"
#include "jetsim/render/renderer.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/render/video.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

telemetry::TelemetryFrame hover(double t) {
  const model::RobotModel& m = test::defaultRobot();
  telemetry::TelemetryFrame f;
  f.t = t;
  f.base_position = Vec3(0.0, 0.0, 5.0);
  f.joint_positions = test::initialPosture(m);
  f.thrust_N = Eigen::VectorXd::Constant(4, 110.0);
  f.thrust_true_N = f.thrust_N;
  f.status = Eigen::VectorXi::Zero(4);
  f.com = Vec3(0.0, 0.0, 4.95);
  f.com_ref = f.com;
  return f;
}

/// CPU seconds used by this process (every thread) and, with children, by the finished ffmpeg processes.
/// On a loaded machine CPU time per frame is the load-independent measure of the one-core cost.
double cpuSeconds(bool children = false) {
  rusage u{};
  getrusage(children ? RUSAGE_CHILDREN : RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void cpuCounters(benchmark::State& state, double cpu_s, long frames) {
  const double ms = 1000.0 * cpu_s / static_cast<double>(std::max(1L, frames));
  state.counters["cpu_ms_per_frame"] = ms;
  state.counters["fps_per_core"] = 1000.0 / ms;
}

render::Renderer& renderer() {
  static render::Renderer r;
  return r;
}

void BM_RenderFrame(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  render::SceneBuilder builder(test::defaultRobot());
  render::Scene scene;
  render::Image image;
  const render::CameraSpec cam = render::parseCamera("chase");
  double t = 0.0;
  // warm-up: the first frame of a size allocates the framebuffers and compiles llvmpipe's shaders
  builder.build(hover(0.0), scene);
  renderer().render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);
  const double cpu0 = cpuSeconds();
  for (auto _ : state) {
    telemetry::TelemetryFrame f = hover(t += 1.0 / 30.0);
    builder.build(f, scene);
    renderer().render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);
    benchmark::DoNotOptimize(image.rgba.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["shapes"] = static_cast<double>(scene.shapes.size());
  cpuCounters(state, cpuSeconds() - cpu0, static_cast<long>(state.iterations()));
}
BENCHMARK(BM_RenderFrame)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime();

/// Where the time goes at 640×480: variant 0 without anti-aliasing, 1 without ground and shadow,
/// 2 without plumes and markers (robot + ground only).
void BM_RenderFrameVariant(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  render::RenderSettings rs;
  if (variant == 0) rs.msaa_samples = 0;
  static render::Renderer no_aa(render::RenderSettings{0});
  render::Renderer& r = variant == 0 ? no_aa : renderer();
  render::SceneOptions o;
  if (variant == 1) o.ground.enabled = false;
  if (variant == 2) o.plumes = o.com_markers = o.com_trail = false;
  render::SceneBuilder builder(test::defaultRobot(), o);
  render::Scene scene;
  render::Image image;
  const render::CameraSpec cam = render::parseCamera("chase");
  builder.build(hover(0.0), scene);
  r.render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), 640, 480, image);
  const double cpu0 = cpuSeconds();
  for (auto _ : state) {
    r.render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), 640, 480, image);
    benchmark::DoNotOptimize(image.rgba.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  cpuCounters(state, cpuSeconds() - cpu0, static_cast<long>(state.iterations()));
  state.SetLabel(variant == 0 ? "no AA" : variant == 1 ? "no ground/shadow" : "no plumes/markers");
}
BENCHMARK(BM_RenderFrameVariant)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SceneBuild(benchmark::State& state) {
  render::SceneBuilder builder(test::defaultRobot());
  render::Scene scene;
  const telemetry::TelemetryFrame f = hover(1.0);
  for (auto _ : state) {
    builder.build(f, scene);
    benchmark::DoNotOptimize(scene.shapes.data());
  }
}
BENCHMARK(BM_SceneBuild)->Unit(benchmark::kMicrosecond);

void BM_Encode(benchmark::State& state) {
  render::SceneBuilder builder(test::defaultRobot());
  const render::Scene scene = builder.build(hover(1.0));
  const render::Image image =
      renderer().render(scene, render::makeCamera(render::parseCamera("chase"), scene.focus, 0.0), 640, 480);
  for (auto _ : state) {
    auto bytes = state.range(0) == 0 ? render::encodeJpeg(image, 80) : render::encodePng(image);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetLabel(state.range(0) == 0 ? "jpeg q80 640x480" : "png level 3 640x480");
}
BENCHMARK(BM_Encode)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Frames rendered and encoded to H.264 per second of wall time; "x_realtime" = video seconds per second.
void BM_VideoEncode(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const std::string path = test::binaryPath("bench-render.mp4");
  render::SceneBuilder builder(test::defaultRobot());
  render::Scene scene;
  render::Image image;
  const render::CameraSpec cam = render::parseCamera("chase");
  builder.build(hover(0.0), scene);
  renderer().render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);  // warm-up
  long frames = 0;
  const double cpu0 = cpuSeconds() + cpuSeconds(true);
  for (auto _ : state) {
    render::VideoEncoder video(path, w, h);
    for (int i = 0; i < 60; ++i) {
      telemetry::TelemetryFrame f = hover(i / 30.0);
      f.thrust_N[1] = 110.0 - i;  // something changes from frame to frame
      builder.build(f, scene);
      renderer().render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);
      video.add(image);
      ++frames;
    }
    video.finish();
  }
  std::filesystem::remove(path);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(frames) / 30.0, benchmark::Counter::kIsRate);
  // one core: render + encode CPU per frame, and the real-time factor it allows at 30 fps
  const double cpu = cpuSeconds() + cpuSeconds(true) - cpu0;
  cpuCounters(state, cpu, frames);
  state.counters["x_realtime_per_core"] = static_cast<double>(frames) / 30.0 / cpu;
}
BENCHMARK(BM_VideoEncode)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

}  // namespace
