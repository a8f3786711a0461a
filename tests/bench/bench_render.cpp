// Renderer benchmarks: one frame of the hovering robot (scene build + OSMesa render) at 640×480 and
// 1280×720 for each renderer mode (legacy = the renderer before docs/decisions/027: 4× MSAA, one draw per
// shape; new = batched + FXAA; and the steps between), the old and new renderer interleaved frame by frame
// (the ratio that survives the machine's drift), the scene build alone, JPEG/PNG encoding, video speed, and
// the CI clip of `jetsim render` (the 4 s around the right-arm fault) for the old and new renderer.
// For "one core" numbers run with LP_NUM_THREADS=1 taskset -c 0.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>

#include "jetsim/render/camera.hpp"
#include "jetsim/render/fxaa.hpp"
#include "jetsim/render/image.hpp"
#include "jetsim/render/renderer.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/render/video.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"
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

/// Renderer modes compared side by side: 0 legacy (4× MSAA, one draw per shape), 1 batched + 4× MSAA,
/// 2 one draw per shape + FXAA, 3 new (batched + FXAA, the default), 4 batched without anti-aliasing.
constexpr int kModes = 5;
const char* modeName(int mode) {
  static const char* names[kModes] = {"legacy: msaa4, per-shape draws", "msaa4, batched", "fxaa, per-shape draws",
                                      "new: fxaa, batched", "no AA, batched"};
  return names[mode];
}
render::RenderSettings modeSettings(int mode) {
  render::RenderSettings s;
  s.antialias = mode <= 1 ? render::Antialias::Msaa : mode == 4 ? render::Antialias::None : render::Antialias::Fxaa;
  s.batched = mode == 1 || mode >= 3;
  return s;
}
render::Renderer& rendererFor(int mode) {
  static std::unique_ptr<render::Renderer> r[kModes];
  if (!r[mode]) r[mode] = std::make_unique<render::Renderer>(modeSettings(mode));
  return *r[mode];
}

/// CPU time of the whole process (llvmpipe's rasteriser threads included), for timing single frames.
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_RenderFrame(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int mode = static_cast<int>(state.range(2));
  render::Renderer& r = rendererFor(mode);
  render::SceneBuilder builder(test::defaultRobot());
  render::Scene scene;
  render::Image image;
  const render::CameraSpec cam = render::parseCamera("chase");
  double t = 0.0;
  // warm-up: the first frame of a size allocates the framebuffers and compiles llvmpipe's shaders
  builder.build(hover(0.0), scene);
  r.render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);
  const double cpu0 = cpuSeconds();
  for (auto _ : state) {
    telemetry::TelemetryFrame f = hover(t += 1.0 / 30.0);
    builder.build(f, scene);
    r.render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);
    benchmark::DoNotOptimize(image.rgba.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["shapes"] = static_cast<double>(scene.shapes.size());
  cpuCounters(state, cpuSeconds() - cpu0, static_cast<long>(state.iterations()));
  state.SetLabel(modeName(mode));
}
BENCHMARK(BM_RenderFrame)
    ->ArgsProduct({{640}, {480}, benchmark::CreateDenseRange(0, kModes - 1, 1)})
    ->Args({1280, 720, 0})
    ->Args({1280, 720, 3})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The old (legacy) and new renderer on the same frames, alternating frame by frame, so that both see the same
/// machine: process CPU per frame for each and their ratio (the figure of docs/decisions/027).
void BM_RenderOldVsNew(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  render::Renderer& old_r = rendererFor(0);
  render::Renderer& new_r = rendererFor(3);
  render::SceneBuilder builder(test::defaultRobot());
  render::Scene scene;
  render::Image image;
  const render::CameraSpec cam = render::parseCamera("chase");
  builder.build(hover(0.0), scene);
  for (render::Renderer* r : {&old_r, &new_r})
    r->render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), w, h, image);  // warm-up
  double old_s = 0.0, new_s = 0.0, t = 0.0;
  long frames = 0;
  for (auto _ : state) {
    builder.build(hover(t += 1.0 / 30.0), scene);
    const render::Camera c = render::makeCamera(cam, scene.focus, scene.heading_rad);
    // alternate which goes first, so that neither always follows the other's cache state
    render::Renderer* order[2] = {&old_r, &new_r};
    if (frames % 2) std::swap(order[0], order[1]);
    for (render::Renderer* r : order) {
      const double c0 = processCpuSeconds();
      r->render(scene, c, w, h, image);
      benchmark::DoNotOptimize(image.rgba.data());
      (r == &old_r ? old_s : new_s) += processCpuSeconds() - c0;
    }
    ++frames;
  }
  const double n = static_cast<double>(std::max(1L, frames));
  state.counters["old_cpu_ms"] = 1000.0 * old_s / n;
  state.counters["new_cpu_ms"] = 1000.0 * new_s / n;
  state.counters["old_over_new"] = new_s > 0.0 ? old_s / new_s : 0.0;
  state.SetLabel("legacy msaa4 per-shape vs fxaa batched, interleaved");
}
BENCHMARK(BM_RenderOldVsNew)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime();

/// Where the time goes at 640×480 with the default renderer: variant 0 without anti-aliasing, 1 without ground
/// and shadow, 2 without plumes and markers (robot + ground only).
void BM_RenderFrameVariant(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  render::Renderer& r = variant == 0 ? rendererFor(4) : renderer();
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

/// The FXAA post-pass alone on a whole aliased 640×480 chase frame (the renderer filters only near objects):
/// 0 as it is, 1 with a threshold nothing passes (the fixed cost: luma and the contrast test). Copy included.
void BM_Fxaa(benchmark::State& state) {
  render::SceneBuilder builder(test::defaultRobot());
  const render::Scene scene = builder.build(hover(1.0));
  const render::Image aliased = rendererFor(4).render(
      scene, render::makeCamera(render::parseCamera("chase"), scene.focus, scene.heading_rad), 640, 480);
  render::Image image;
  render::FxaaScratch scratch;
  render::FxaaSettings fs;
  if (state.range(0) == 1) fs.edge_threshold = 10.0;
  long changed = 0;
  for (auto _ : state) {
    image = aliased;
    render::applyFxaa(image, scratch, fs);
    benchmark::DoNotOptimize(image.rgba.data());
  }
  for (std::size_t i = 0; i < image.rgba.size(); i += 4)
    changed += std::memcmp(image.rgba.data() + i, aliased.rgba.data() + i, 3) != 0 ? 1 : 0;
  state.counters["changed_pixels"] = static_cast<double>(changed);
  state.SetLabel(state.range(0) == 0 ? "whole frame" : "whole frame, no pixel passes");
}
BENCHMARK(BM_Fxaa)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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

/// Telemetry of the CI clip's scenario (paper-right-arm-fault.json) from the start of the CoM trail to the end
/// of the clip, recorded once, and the wall time the session took to reach the end of the clip.
struct ClipTelemetry {
  std::vector<telemetry::TelemetryFrame> frames;
  std::vector<render::FaultMark> faults;
  std::string name;
  double sim_wall_s = 0.0, telemetry_dt = 0.01;
};
constexpr double kClipFrom = 13.0, kClipTo = 17.0, kClipFps = 30.0;

const ClipTelemetry& clipTelemetry() {
  static const ClipTelemetry clip = [] {
    ClipTelemetry c;
    const scenario::Scenario sc = scenario::loadScenario(test::sourcePath("scenarios/paper-right-arm-fault.json"));
    c.name = sc.name;
    c.telemetry_dt = 1.0 / sc.rates.control_hz;
    for (const signals::FaultEvent& e : sc.faults)
      c.faults.push_back({e.jet, std::string(signals::toString(e.kind)), e.t});
    const auto t0 = std::chrono::steady_clock::now();
    session::Session run(sc);
    render::SceneOptions o;
    while (run.tick()) {
      const telemetry::TelemetryFrame& f = run.frame();
      if (f.t >= kClipFrom - o.trail_s) c.frames.push_back(f);
      if (f.t > kClipTo + c.telemetry_dt) break;
    }
    c.sim_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return c;
  }();
  return clip;
}

/// The CI clip (`jetsim render paper-right-arm-fault.json --from 13 --to 17 --size 640x480 --camera chase
/// --fps 30`, frame selection as in server/src/cmd_render.cpp) rendered and encoded by mode 0 (legacy) and 3
/// (new): frames per second of wall time and how many seconds of video per second that is; "with_sim" adds the
/// simulation the command does first (recorded once), as the command's own "x real time" does.
void BM_CiClip(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  const ClipTelemetry& clip = clipTelemetry();
  const std::string path = test::binaryPath("bench-clip-" + std::to_string(mode) + ".mp4");
  render::Renderer& r = rendererFor(mode);
  const render::CameraSpec cam = render::parseCamera("chase");
  const long total = std::lround((kClipTo - kClipFrom) * kClipFps);
  long frames = 0;
  double wall = 0.0;
  const double cpu0 = cpuSeconds() + cpuSeconds(true);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    render::SceneOptions o;
    o.scenario_name = clip.name;
    render::SceneBuilder builder(test::defaultRobot(), o, clip.faults);
    render::VideoEncoder video(path, 640, 480, render::VideoSettings{kClipFps});
    render::Scene scene;
    render::Image image;
    long next = 0;
    for (const telemetry::TelemetryFrame& f : clip.frames) {
      builder.pushTrail(f.t, f.com);
      while (next < total && kClipFrom + static_cast<double>(next) / kClipFps <= f.t + 0.5 * clip.telemetry_dt) {
        builder.build(f, scene);
        r.render(scene, render::makeCamera(cam, scene.focus, scene.heading_rad), 640, 480, image);
        video.add(image);
        ++next;
      }
    }
    video.finish();
    frames += next;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::filesystem::remove(path);
  const double iters = static_cast<double>(state.iterations()), video_s = static_cast<double>(total) / kClipFps;
  state.counters["fps"] = static_cast<double>(frames) / wall;
  state.counters["x_realtime"] = static_cast<double>(frames) / kClipFps / wall;
  state.counters["x_realtime_with_sim"] = video_s / (clip.sim_wall_s + wall / iters);
  state.counters["sim_s"] = clip.sim_wall_s;
  cpuCounters(state, cpuSeconds() + cpuSeconds(true) - cpu0, frames);
  state.SetLabel(modeName(mode));
}
BENCHMARK(BM_CiClip)->Arg(0)->Arg(3)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

}  // namespace
