// `jetsim render RUN_DIR_OR_SCENARIO --out FILE.mp4 [--fps 30] [--size 1280x720] [--camera chase]
//  [--from S] [--to S] [--scenario FILE] [--set path=value]... [--collision-spheres] [--exhaust-lines]`:
// renders a run as an H.264/yuv420p MP4 (render/README.md). From a scenario it simulates (as fast as it can)
// and renders the frames in [from, to]; from a run directory it replays DIR/log.csv (the robot comes from the
// scenario the run was made from: DIR/scenario.json, summary.json's scenario, or --scenario).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "jetsim/common/error.hpp"
#include "jetsim/common/validate.hpp"
#include "jetsim/model/loader.hpp"
#include "jetsim/render/camera.hpp"
#include "jetsim/render/renderer.hpp"
#include "jetsim/render/replay.hpp"
#include "jetsim/render/scene.hpp"
#include "jetsim/render/video.hpp"
#include "jetsim/scenario/scenario.hpp"
#include "jetsim/session/session.hpp"

namespace jetsim::cli {

namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string source, out, scenario, camera = "chase";
  double fps = 30.0;
  int width = 1280, height = 720;
  std::optional<double> from, to;
  std::vector<std::string> overrides;
  bool spheres = false, exhaust = false;
};

double parseSeconds(const std::string& flag, const std::string& s) {
  double v = 0.0;
  if (!parseFiniteNumber(s, v) || v < 0.0)
    throwInputError("jetsim render: " + flag, "expected a non-negative number, got '" + s + "'");
  return v;
}

RenderArgs parseArgs(const std::vector<std::string>& args) {
  RenderArgs r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throwInputError("jetsim render", std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--out") {
      r.out = value("--out");
    } else if (a == "--fps") {
      r.fps = parseSeconds("--fps", value("--fps"));
      if (!(r.fps >= 1.0 && r.fps <= 120.0)) throwInputError("jetsim render: --fps", "must be within [1, 120]");
    } else if (a == "--size") {
      std::tie(r.width, r.height) = render::parseSize(value("--size"));
      if (r.width % 2 || r.height % 2)
        throwInputError("jetsim render: --size", "width and height must be even (H.264 yuv420p)");
    } else if (a == "--camera") {
      r.camera = value("--camera");
      render::parseCamera(r.camera);
    } else if (a == "--from") {
      r.from = parseSeconds("--from", value("--from"));
    } else if (a == "--to") {
      r.to = parseSeconds("--to", value("--to"));
    } else if (a == "--scenario") {
      r.scenario = value("--scenario");
    } else if (a == "--set") {
      r.overrides.push_back(value("--set"));
    } else if (a == "--collision-spheres") {
      r.spheres = true;
    } else if (a == "--exhaust-lines") {
      r.exhaust = true;
    } else if (!a.empty() && a[0] == '-') {
      throwInputError("jetsim render", "unknown option '" + a + "'");
    } else if (r.source.empty()) {
      r.source = a;
    } else {
      throwInputError("jetsim render", "more than one input given ('" + r.source + "', '" + a + "')");
    }
  }
  if (r.source.empty()) throwInputError("jetsim render", "missing RUN_DIR or SCENARIO.json");
  if (r.out.empty()) throwInputError("jetsim render", "missing --out FILE.mp4");
  if (r.from && r.to && !(*r.to > *r.from))
    throwInputError("jetsim render: --from/--to", "--to must be greater than --from");
  return r;
}

void progress(long done, long total, double t, double fps_now) {
  constexpr int kWidth = 40;
  const int filled = total > 0 ? static_cast<int>(kWidth * done / total) : kWidth;
  std::fprintf(stderr, "\r[");
  for (int i = 0; i < kWidth; ++i) std::fputc(i < filled ? '#' : '.', stderr);
  std::fprintf(stderr, "] frame %ld/%ld  t %.2f s  %.1f fps ", done, total, t, fps_now);
  std::fflush(stderr);
}

/// Renders the frames of a stream of telemetry: frame i (0 ≤ i < total) shows time from + i / fps, drawn
/// from the telemetry frame nearest to it (the first with t ≥ t_i − half a telemetry period).
class ClipWriter {
 public:
  ClipWriter(const RenderArgs& a, const model::RobotModel& robot, render::SceneOptions options,
             std::vector<render::FaultMark> faults, double from, double to, double telemetry_dt)
      : args_(a),
        builder_(robot, std::move(options), std::move(faults)),
        video_(a.out, a.width, a.height, render::VideoSettings{a.fps}),
        camera_(render::parseCamera(a.camera)),
        from_(from),
        half_dt_(0.5 * telemetry_dt),
        total_(std::lround((to - from) * a.fps)),
        tty_(isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}

  long total() const { return total_; }
  long done() const { return next_; }
  bool finished() const { return next_ >= total_; }
  double nextTime() const { return from_ + static_cast<double>(next_) / args_.fps; }

  /// Feeds one telemetry frame (in time order).
  void feed(const telemetry::TelemetryFrame& f) {
    if (f.t >= from_ - builder_.options().trail_s) builder_.pushTrail(f.t, f.com.allFinite() ? f.com : Vec3::Zero());
    while (!finished() && nextTime() <= f.t + half_dt_) emit(f);
    last_ = f;
    have_last_ = true;
  }
  /// Pads the clip with the last frame when the telemetry ended early (a run that stopped).
  long pad() {
    long padded = 0;
    while (!finished() && have_last_) {
      emit(last_);
      ++padded;
    }
    return padded;
  }
  double finish() {
    if (tty_) std::fputc('\n', stderr);
    video_.finish();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  void emit(const telemetry::TelemetryFrame& f) {
    builder_.build(f, scene_);
    renderer_.render(scene_, render::makeCamera(camera_, scene_.focus, scene_.heading_rad), args_.width, args_.height,
                     image_);
    video_.add(image_);
    ++next_;
    if (tty_ && (next_ % 5 == 0 || next_ == total_)) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      progress(next_, total_, f.t, wall > 0 ? next_ / wall : 0.0);
    }
  }

  const RenderArgs& args_;
  render::SceneBuilder builder_;
  render::Renderer renderer_;
  render::VideoEncoder video_;
  render::CameraSpec camera_;
  render::Scene scene_;
  render::Image image_;
  double from_, half_dt_;
  long total_, next_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  telemetry::TelemetryFrame last_;
  bool have_last_ = false;
};

/// Fills what an older session's frame does not carry yet (base position, joints, true thrust) from the
/// plant's exact state, so that a scenario always renders.
void completeFrame(session::Session& s, telemetry::TelemetryFrame& f) {
  const model::RobotModel& m = s.robot();
  if (f.joint_positions.size() != m.dofs()) {
    Configuration q;
    Velocity nu;
    s.plant().state(q, nu);
    f.base_position = q.p_WB;
    f.joint_positions = q.s;
  }
  if (f.thrust_true_N.size() != static_cast<long>(m.jets.size())) f.thrust_true_N = s.plant().truth().thrust_N;
}

render::SceneOptions sceneOptions(const RenderArgs& a, const std::string& name) {
  render::SceneOptions o;
  o.scenario_name = name;
  o.collision_spheres = a.spheres;
  o.exhaust_lines = a.exhaust;
  return o;
}

void report(const RenderArgs& a, long frames, long padded, double wall) {
  const double duration = static_cast<double>(frames) / a.fps;
  std::cout << "wrote " << a.out << ": " << frames << " frames, " << a.width << "x" << a.height << ", " << a.fps
            << " fps, " << duration << " s of video in " << wall << " s (x" << (wall > 0 ? duration / wall : 0.0)
            << " real time)\n";
  if (padded > 0) std::cout << "  the run ended early: the last " << padded << " frames repeat its final state\n";
}

int renderScenario(const RenderArgs& a) {
  const scenario::Scenario sc = scenario::loadScenario(a.source, a.overrides);
  if (sc.openEnded() && !a.to)
    throwInputError("jetsim render: --to", "the scenario is open-ended: give the end of the clip with --to SECONDS");
  const double from = a.from.value_or(0.0), to = a.to.value_or(sc.duration_s);
  if (to > sc.duration_s + 1e-9)
    throwInputError("jetsim render: --to", "the scenario lasts " + std::to_string(sc.duration_s) + " s");
  if (!(to > from)) throwInputError("jetsim render: --from/--to", "--to must be greater than --from");
  std::vector<render::FaultMark> faults;
  for (const signals::FaultEvent& e : sc.faults) faults.push_back({e.jet, std::string(signals::toString(e.kind)), e.t});

  session::Session run(sc);
  ClipWriter clip(a, run.robot(), sceneOptions(a, sc.name), faults, from, to, 1.0 / sc.rates.control_hz);
  telemetry::TelemetryFrame f;
  while (!clip.finished() && run.tick()) {
    f = run.frame();
    completeFrame(run, f);
    clip.feed(f);
  }
  const long padded = clip.pad();
  const double wall = clip.finish();
  report(a, clip.total(), padded, wall);
  return 0;
}

int renderRunDir(const RenderArgs& a) {
  const std::string scenario_path = !a.scenario.empty() ? a.scenario : render::findRunScenario(a.source).value_or("");
  if (scenario_path.empty())
    throwInputError(a.source, "cannot tell which scenario (robot) this run used: pass --scenario FILE.json");
  const scenario::Scenario sc = scenario::loadScenario(scenario_path, a.overrides);
  const model::RobotModel robot = model::loadRobotModel(
      sc.robot.urdf, model::readControlledJoints(sc.robot.controlled_joints), model::readJets(sc.robot.jets));
  const render::RunLog log = render::readRunLog(a.source, robot);
  const double t0 = log.frames.front().t, t1 = log.frames.back().t;
  const double dt = log.frames.size() > 1 ? (t1 - t0) / static_cast<double>(log.frames.size() - 1) : 0.01;
  const double from = a.from.value_or(t0), to = a.to.value_or(t1 + dt);
  if (!(to > from)) throwInputError("jetsim render: --from/--to", "--to must be greater than --from");
  if (from > t1 + dt) throwInputError("jetsim render: --from", "the log ends at " + std::to_string(t1) + " s");
  ClipWriter clip(a, robot, sceneOptions(a, log.scenario_name.empty() ? sc.name : log.scenario_name), log.faults, from,
                  to, dt);
  for (const telemetry::TelemetryFrame& f : log.frames) {
    if (clip.finished()) break;
    clip.feed(f);
  }
  const long padded = clip.pad();
  const double wall = clip.finish();
  report(a, clip.total(), padded, wall);
  return 0;
}

int cmdRender(const std::vector<std::string>& args) {
  const RenderArgs a = parseArgs(args);
  std::error_code ec;
  if (fs::is_directory(a.source, ec)) {
    const fs::path parent = fs::path(a.out).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    return renderRunDir(a);
  }
  if (!fs::is_regular_file(a.source, ec)) throwInputError(a.source, "no such run directory or scenario file");
  const fs::path parent = fs::path(a.out).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throwInputError(parent.string(), "cannot create the output directory: " + ec.message());
  }
  return renderScenario(a);
}

const CommandRegistration kRegistration{
    {"render",
     "  render RUN_DIR_OR_SCENARIO --out FILE.mp4 [--fps 30] [--size 1280x720] [--camera chase]\n"
     "         [--from S] [--to S] [--scenario FILE] [--set path.to.key=value]... [--collision-spheres]\n"
     "         [--exhaust-lines]\n"
     "      render a run as H.264 MP4 (offscreen, OSMesa + ffmpeg): a scenario is simulated, a run directory\n"
     "      (from `jetsim run --out DIR`) is replayed from DIR/log.csv; cameras: front, side, top, chase,\n"
     "      orbit:AZ,EL[,DIST] (deg, m)\n",
     cmdRender, 50}};

}  // namespace

}  // namespace jetsim::cli
