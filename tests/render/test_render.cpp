// OSMesa renders: a hovering robot is drawn (not blank) where the camera projects it, with a head above its
// shoulders, both the healthy and the failed plume colours show in a fault frame, rendering is deterministic
// (default and legacy paths), the batched draws show what one draw per shape shows, FXAA changes edges only,
// the real iRonCub URDF draws with its fallbacks; FXAA on synthetic images; PNG/JPEG encodings; the live
// renderer.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <png.h>

#include <chrono>
#include <filesystem>
#include <set>

#include "jetsim/common/error.hpp"
#include "jetsim/render/camera.hpp"
#include "jetsim/render/font.hpp"
#include "jetsim/render/fxaa.hpp"
#include "jetsim/render/image.hpp"
#include "jetsim/render/live_renderer.hpp"
#include "jetsim/render/renderer.hpp"
#include "jetsim/render/scene.hpp"
#include "render_test_support.hpp"

namespace jetsim::render {
namespace {

using test::countColor;
using test::countDifferent;
using test::defaultRobot;
using test::hoverFrame;

/// One renderer for the whole suite (creating an OSMesa context costs a few ms).
Renderer& renderer() {
  static Renderer r;
  return r;
}

/// Keeps a rendered frame under build/artifacts/ for people to look at.
void saveArtifact(const std::string& name, const Image& img) {
  std::filesystem::create_directories(test::binaryPath("artifacts"));
  writeFile(test::binaryPath("artifacts/" + name), encodePng(img));
}

Scene robotOnly(const telemetry::TelemetryFrame& f) {
  SceneOptions o;
  o.plumes = false;
  o.overlay = false;
  o.com_trail = false;
  o.com_markers = false;
  o.ground.enabled = false;
  SceneBuilder b(defaultRobot(), o);
  return b.build(f);
}

TEST(Render, HoveringRobotIsNotBlank) {
  SceneBuilder builder(defaultRobot());
  const Scene scene = builder.build(hoverFrame());
  const Camera cam = makeCamera(parseCamera("chase"), scene.focus, scene.heading_rad);
  const Image img = renderer().render(scene, cam, 320, 240);
  saveArtifact("render-hover-chase.png", img);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  ASSERT_EQ(img.rgba.size(), 320u * 240u * 4u);
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i < img.rgba.size(); i += 4)
    colours.insert(img.rgba[i] | (img.rgba[i + 1] << 8) | (img.rgba[i + 2] << 16));
  EXPECT_GT(colours.size(), 200u) << "shaded geometry, not a flat fill";
  // the robot itself covers a good part of the picture: compare with the same scene without it
  Scene empty = scene;
  empty.shapes.clear();
  empty.lines.clear();
  const Image bare = renderer().render(empty, cam, 320, 240);
  EXPECT_GT(countDifferent(img, bare, 8), 320 * 240 / 50);
  EXPECT_EQ(renderer().settings().antialias, Antialias::Fxaa);
  EXPECT_EQ(renderer().samples(), 1) << "FXAA draws one sample per pixel";
}

TEST(Render, DefaultRobotHasAHeadAboveItsShoulders) {
  const telemetry::TelemetryFrame f = hoverFrame();
  const Scene scene = robotOnly(f);
  Scene bare_scene = scene;
  bare_scene.shapes.clear();
  for (const char* name : {"chase", "front", "side"}) {  // pictures for people, under build/artifacts
    SceneBuilder b(defaultRobot());
    const Scene full = b.build(f);
    saveArtifact(std::string("render-robot-") + name + ".png",
                 renderer().render(full, makeCamera(parseCamera(name), full.focus, full.heading_rad), 640, 480));
  }
  // front view, robot only: the silhouette's top tenth (the head) is much narrower than its widest row
  const Camera cam = makeCamera(parseCamera("front"), scene.focus, scene.heading_rad);
  const Image img = renderer().render(scene, cam, 640, 480), bare = renderer().render(bare_scene, cam, 640, 480);
  std::vector<int> width(480, 0);
  int top = 480, bottom = -1;
  for (int y = 0; y < 480; ++y) {
    int x0 = 640, x1 = -1;
    for (int x = 0; x < 640; ++x) {
      const std::uint8_t *a = img.pixel(x, y), *b = bare.pixel(x, y);
      if (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) <= 24) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
    }
    if (x1 < 0) continue;
    width[static_cast<std::size_t>(y)] = x1 - x0 + 1;
    top = std::min(top, y);
    bottom = std::max(bottom, y);
  }
  ASSERT_GT(bottom - top, 100) << "the robot is tall in the picture";
  const int widest = *std::max_element(width.begin(), width.end());
  int head = 0;
  for (int y = top; y < top + (bottom - top) / 10; ++y) head = std::max(head, width[static_cast<std::size_t>(y)]);
  EXPECT_LT(head, 0.4 * widest) << "head " << head << " px wide, widest row " << widest << " px";
  EXPECT_GT(head, 0.1 * widest) << "head " << head << " px wide, widest row " << widest << " px";
}

TEST(Render, RobotPixelsSitWhereTheCameraProjectsItsCom) {
  const telemetry::TelemetryFrame f = hoverFrame(Vec3(0.4, -0.2, 2.0));
  SceneOptions o;
  o.plumes = false;
  o.overlay = false;
  o.com_trail = false;
  o.ground.enabled = false;
  SceneBuilder builder(defaultRobot(), o);
  const Scene scene = builder.build(f);
  // an off-centre camera, so that the projection is not trivially the image centre
  const Camera cam = Camera::lookAt(scene.com + Vec3(-2.2, -1.1, 0.6), scene.com + Vec3(0.25, -0.15, 0.2));
  const int W = 640, H = 480;
  const Image img = renderer().render(scene, cam, W, H);
  const Vec2 p = *cam.project(scene.com, W, H);
  ASSERT_GT(std::abs(p.x() - W / 2), 40.0);

  // the CoM marker (flat magenta, drawn through the robot) is centred on the projected CoM
  double sx = 0, sy = 0;
  long n = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::uint8_t* px = img.pixel(x, y);
      if (px[0] > 230 && px[1] < 30 && px[2] > 230) {
        sx += x + 0.5;
        sy += y + 0.5;
        ++n;
      }
    }
  ASSERT_GT(n, 20);
  EXPECT_NEAR(sx / n, p.x(), 1.5);
  EXPECT_NEAR(sy / n, p.y(), 1.5);

  // the robot's silhouette surrounds the projected CoM
  Scene empty = scene;
  empty.shapes.clear();
  empty.lines.clear();
  const Image bare = renderer().render(empty, cam, W, H);
  int x0 = W, x1 = -1, y0 = H, y1 = -1;
  double cx = 0, cy = 0;
  long m = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::uint8_t *a = img.pixel(x, y), *b = bare.pixel(x, y);
      if (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) <= 12) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
      cx += x + 0.5;
      cy += y + 0.5;
      ++m;
    }
  ASSERT_GT(m, 2000);
  EXPECT_GT(p.x(), x0);
  EXPECT_LT(p.x(), x1);
  EXPECT_GT(p.y(), y0);
  EXPECT_LT(p.y(), y1);
  // the CoM of a humanoid sits near the middle of its silhouette
  EXPECT_NEAR(cx / m, p.x(), 0.25 * (x1 - x0));
  EXPECT_NEAR(cy / m, p.y(), 0.25 * (y1 - y0));
}

TEST(Render, FaultFrameShowsHealthyAndFailedPlumeColours) {
  SceneOptions o;
  o.overlay = false;  // the overlay text uses the status colours too; count plume pixels only
  SceneBuilder builder(defaultRobot(), o, {{1, "shutdown", 15.0}});
  telemetry::TelemetryFrame f = hoverFrame(Vec3(0, 0, 5.0), 15.3);
  f.status << 0, 1, 0, 0;
  f.thrust_N << 104.0, 60.0, 124.0, 124.0;
  f.thrust_true_N << 104.0, 55.0, 124.0, 124.0;
  const Scene scene = builder.build(f);
  const Camera cam = makeCamera(parseCamera("front"), scene.focus, scene.heading_rad);
  const Image img = renderer().render(scene, cam, 640, 480);
  saveArtifact("render-fault-front.png", img);
  const long healthy = countColor(img, statusColor(0), 6), failed = countColor(img, statusColor(1), 6);
  EXPECT_GT(healthy, 150) << "healthy plume pixels";
  EXPECT_GT(failed, 40) << "failed plume pixels";
  EXPECT_GT(countColor(img, injectedOutlineColor(), 40), 5) << "the injected-truth outline";
  // and a healthy frame has no failed colour
  f.status.setZero();
  const Image ok = renderer().render(builder.build(f), cam, 640, 480);
  EXPECT_EQ(countColor(ok, statusColor(1), 6), 0);
}

TEST(Render, SameFrameRenderedTwiceIsIdentical) {
  SceneBuilder builder(defaultRobot());
  telemetry::TelemetryFrame f = hoverFrame(Vec3(0, 0, 1.5), 3.0);
  f.status << 0, 1, 2, 0;
  const Scene scene = builder.build(f);
  const Camera cam = makeCamera(parseCamera("orbit:35,20,3"), scene.focus, scene.heading_rad);
  const Image a = renderer().render(scene, cam, 400, 300);
  const Image other = renderer().render(scene, makeCamera(parseCamera("top"), scene.focus, 0.0), 256, 256);
  const Image b = renderer().render(scene, cam, 400, 300);
  Renderer second;
  const Image c = second.render(scene, cam, 400, 300);
  EXPECT_TRUE(a.rgba == b.rgba) << countDifferent(a, b) << " pixels differ";
  EXPECT_TRUE(a.rgba == c.rgba) << countDifferent(a, c) << " pixels differ with a second context";
  EXPECT_EQ(other.width, 256) << "a render at another size in between changes nothing";
  // the legacy path (4× MSAA, one draw per shape) is deterministic too
  Renderer legacy(RenderSettings::legacy()), legacy2(RenderSettings::legacy());
  const Image d = legacy.render(scene, cam, 400, 300), e = legacy2.render(scene, cam, 400, 300);
  EXPECT_EQ(legacy.samples(), 4) << legacy.info();
  EXPECT_TRUE(d.rgba == e.rgba) << countDifferent(d, e) << " pixels differ (legacy)";
  EXPECT_FALSE(d.rgba == a.rgba) << "legacy and default are different paths";
}

TEST(Render, BatchedDrawsShowWhatPerShapeDrawsShow) {
  SceneBuilder builder(defaultRobot());
  telemetry::TelemetryFrame f = hoverFrame(Vec3(0, 0, 1.5), 3.0);
  f.status << 0, 1, 2, 0;
  const Scene scene = builder.build(f);
  Scene bare_scene = scene;
  bare_scene.shapes.clear();
  bare_scene.lines.clear();
  RenderSettings per_shape = RenderSettings::noAntialias();
  per_shape.batched = false;
  Renderer batched(RenderSettings::noAntialias()), unbatched(per_shape);
  for (const char* name : {"chase", "front", "orbit:60,40,2"}) {
    const Camera cam = makeCamera(parseCamera(name), scene.focus, scene.heading_rad);
    const Image a = batched.render(scene, cam, 320, 240), b = unbatched.render(scene, cam, 320, 240);
    const Image bare = batched.render(bare_scene, cam, 320, 240);
    const long robot = countDifferent(a, bare, 8);
    ASSERT_GT(robot, 1500) << name;
    // tessellation and rounding differ (and so do the shading of coarse spheres): a few edge pixels, no shapes
    EXPECT_LT(countDifferent(a, b, 40), robot / 15) << name;
  }
}

TEST(Render, FxaaChangesOnlyPixelsAtEdges) {
  SceneBuilder builder(defaultRobot());
  const Scene scene = builder.build(hoverFrame(Vec3(0, 0, 1.5), 3.0));
  const Camera cam = makeCamera(parseCamera("chase"), scene.focus, scene.heading_rad);
  Renderer aliased(RenderSettings::noAntialias());
  Scene no_text = scene;  // without text, grid and lines, which the two settings draw differently
  no_text.overlay.clear();
  no_text.lines.clear();
  no_text.ground.grid_spacing = 0.0;
  const Image raw = aliased.render(no_text, cam, 640, 480), aa = renderer().render(no_text, cam, 640, 480);
  long changed = 0, flat = 0;
  for (int y = 1; y + 1 < 480; ++y)
    for (int x = 1; x + 1 < 640; ++x) {
      const std::uint8_t *p = raw.pixel(x, y), *q = aa.pixel(x, y);
      if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) continue;
      ++changed;
      int contrast = 0;  // the largest channel range over the pixel and its 4-neighbours in the aliased image
      for (int c = 0; c < 3; ++c) {
        int lo = p[c], hi = p[c];
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
          lo = std::min<int>(lo, raw.pixel(x + dx, y + dy)[c]);
          hi = std::max<int>(hi, raw.pixel(x + dx, y + dy)[c]);
        }
        contrast = std::max(contrast, hi - lo);
      }
      flat += contrast < 7 ? 1 : 0;  // below FXAA's minimum contrast (0.0312 in luma, 8 levels)
    }
  EXPECT_GT(changed, 640 * 480 / 500) << "edges were smoothed";
  EXPECT_LT(changed, 640 * 480 / 10) << "only edges";
  EXPECT_EQ(flat, 0) << "a pixel without an edge next to it changed";
}

TEST(Render, RealIronCubUrdfRendersWithPrimitiveFallbacks) {
  const model::RobotModel* robot = test::realRobot();
  if (!robot) GTEST_SKIP() << "../shared/models/iRonCub-Mk1_1 is not available";
  SceneBuilder builder(*robot);
  telemetry::TelemetryFrame f;
  f.t = 1.0;
  f.base_position = Vec3(0, 0, 1.2);
  f.joint_positions = Eigen::VectorXd::Zero(robot->dofs());
  f.thrust_N = Eigen::VectorXd::Constant(4, 105.0);
  f.status = Eigen::VectorXi::Zero(4);
  f.com = f.com_ref = Vec3::Constant(std::nan(""));  // not in the frame: the scene uses the model's CoM
  const Scene scene = builder.build(f);
  Scene empty = scene;
  empty.shapes.clear();
  empty.lines.clear();
  for (const char* cam_name : {"front", "side"}) {
    const Camera cam = makeCamera(parseCamera(cam_name), scene.focus, scene.heading_rad);
    const Image img = renderer().render(scene, cam, 320, 240);
    saveArtifact(std::string("render-ironcub-") + cam_name + ".png", img);
    const Image bare = renderer().render(empty, cam, 320, 240);
    EXPECT_GT(countDifferent(img, bare, 8), 320 * 240 / 40) << cam_name;
  }
}

TEST(Render, RejectsBadSizes) {
  const Scene scene = robotOnly(hoverFrame());
  const Camera cam = makeCamera(parseCamera("front"), scene.focus, 0.0);
  EXPECT_THROW(renderer().render(scene, cam, 8, 100), InputError);
  EXPECT_THROW(renderer().render(scene, cam, 100, 5000), InputError);
}

Image decodePng(const std::vector<std::uint8_t>& bytes) {
  png_image p{};
  p.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_memory(&p, bytes.data(), bytes.size())) << p.message;
  p.format = PNG_FORMAT_RGBA;
  Image out;
  out.resize(static_cast<int>(p.width), static_cast<int>(p.height));
  EXPECT_TRUE(png_image_finish_read(&p, nullptr, out.rgba.data(), 0, nullptr)) << p.message;
  return out;
}

TEST(Encoding, PngRoundTripsAndJpegIsWellFormed) {
  const Scene scene = robotOnly(hoverFrame());
  const Image img = renderer().render(scene, makeCamera(parseCamera("side"), scene.focus, 0.0), 160, 120);
  const std::vector<std::uint8_t> png = encodePng(img);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  const Image back = decodePng(png);
  EXPECT_EQ(back.width, 160);
  EXPECT_EQ(back.height, 120);
  EXPECT_TRUE(back.rgba == img.rgba);
  const std::vector<std::uint8_t> jpg = encodeJpeg(img, 80);
  ASSERT_GT(jpg.size(), 100u);
  EXPECT_EQ(jpg[0], 0xFF);
  EXPECT_EQ(jpg[1], 0xD8);
  EXPECT_EQ(jpg[jpg.size() - 2], 0xFF);
  EXPECT_EQ(jpg[jpg.size() - 1], 0xD9);
  EXPECT_LT(jpg.size(), png.size());
}

/// A white half-plane on black, bounded by a line of slope 1/5 (long aliased steps), and a flat grey square.
Image slantedEdge() {
  Image img;
  img.resize(120, 80);
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 120; ++x) {
      std::uint8_t* p = img.pixel(x, y);
      const bool white = y > 20 + x / 5;
      const bool grey = x >= 90 && y < 15;
      p[0] = p[1] = p[2] = grey ? 128 : white ? 255 : 0;
      p[3] = 255;
    }
  return img;
}

TEST(Fxaa, BlendsAcrossAStaircaseAndLeavesFlatAreas) {
  const Image src = slantedEdge();
  Image out = src;
  applyFxaa(out);
  long blended = 0, flat_changed = 0;
  for (int y = 1; y + 1 < 80; ++y)
    for (int x = 1; x + 1 < 120; ++x) {
      const std::uint8_t* p = out.pixel(x, y);
      const std::uint8_t* s = src.pixel(x, y);
      const bool flat = s[0] == src.pixel(x - 1, y)[0] && s[0] == src.pixel(x + 1, y)[0] &&
                        s[0] == src.pixel(x, y - 1)[0] && s[0] == src.pixel(x, y + 1)[0];
      if (p[0] != s[0]) {
        if (flat) ++flat_changed;
        if (std::abs(y - (20 + x / 5)) <= 2) ++blended;
      }
      EXPECT_EQ(p[0], p[1]);  // grey stays grey
      EXPECT_EQ(p[3], 255);
    }
  EXPECT_EQ(flat_changed, 0) << "pixels equal to their four neighbours stay as they are";
  EXPECT_GT(blended, 60) << "most of the 120 edge columns get an intermediate value";
  // the steps become a ramp: down each column crossing the edge, values run monotonically from black to white
  for (int x = 5; x < 85; ++x)
    for (int y = 10; y < 40; ++y) EXPECT_LE(out.pixel(x, y)[0], out.pixel(x, y + 1)[0]) << x << "," << y;
  Image again = src;
  applyFxaa(again);
  EXPECT_TRUE(again.rgba == out.rgba) << "deterministic";
  Image uniform;
  uniform.resize(32, 32);
  std::fill(uniform.rgba.begin(), uniform.rgba.end(), 77);
  Image u = uniform;
  applyFxaa(u);
  EXPECT_TRUE(u.rgba == uniform.rgba);
}

TEST(Font, DrawsTextInsideTheImage) {
  Image img;
  img.resize(64, 16);
  const unsigned char white[3] = {255, 255, 255};
  drawText(img, 1, 1, "t=1.5", white, 1);
  long lit = 0;
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) lit += img.rgba[i] == 255 ? 1 : 0;
  EXPECT_GT(lit, 20);
  EXPECT_EQ(textWidth("t=1.5", 2), 60);
  drawText(img, 60, 10, "clipped at the border", white, 3);  // must not write outside the buffer
}

TEST(LiveRenderer, StreamsJpegFramesAndRendersOnDemand) {
  LiveSettings s;
  s.width = 320;
  s.height = 240;
  s.fps = 30.0;
  s.encode_png = true;
  LiveRenderer live(defaultRobot(), s);
  live.setScenarioName("hover");
  EXPECT_EQ(live.latest(), nullptr);
  // before any telemetry: on-demand frames still work (the robot at rest)
  const std::vector<std::uint8_t> first = live.renderNow(FrameRequest{});
  EXPECT_EQ(first[0], 0xFF);

  telemetry::TelemetryFrame f = hoverFrame();
  std::shared_ptr<const EncodedFrame> got;
  for (int i = 0; i < 200 && !got; ++i) {  // publish like the sim does, until the stream produces a frame
    f.t = 10.0 + 0.01 * i;
    live.publish(f);
    got = live.waitNext(0, std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(got->sequence, 1u);
  EXPECT_EQ(got->width, 320);
  EXPECT_EQ(got->jpeg[0], 0xFF);
  EXPECT_EQ(got->jpeg[1], 0xD8);
  EXPECT_EQ(decodePng(got->png).width, 320);
  // a newer frame comes after further publishing; without new telemetry nothing new is drawn
  std::shared_ptr<const EncodedFrame> next;
  for (int i = 0; i < 200 && !next; ++i) {
    f.t += 0.01;
    live.publish(f);
    next = live.waitNext(got->sequence, std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(next);
  EXPECT_GT(next->sequence, got->sequence);

  const FrameRequest png_req = parseFrameRequest("200", "150", "side", FrameRequest::Format::Png);
  const Image decoded = decodePng(live.renderNow(png_req));
  EXPECT_EQ(decoded.width, 200);
  EXPECT_EQ(decoded.height, 150);
  const Image direct = live.renderImage(png_req);
  EXPECT_TRUE(direct.rgba == decoded.rgba);

  EXPECT_THROW(parseFrameRequest("12x", "", "", FrameRequest::Format::Jpeg), InputError);
  EXPECT_THROW(parseFrameRequest("8", "8", "", FrameRequest::Format::Jpeg), InputError);
  EXPECT_THROW(parseFrameRequest("", "", "sideways", FrameRequest::Format::Jpeg), InputError);
  FrameRequest bad;
  bad.camera = "nope";
  EXPECT_THROW(live.renderNow(bad), InputError);
  EXPECT_THROW(live.setStreamCamera("nope"), InputError);
  const LiveRenderer::Stats st = live.stats();
  EXPECT_GE(st.stream_frames, 2u);
  EXPECT_GE(st.on_demand, 3u);
  EXPECT_THAT(st.renderer, testing::HasSubstr("llvmpipe"));
}

}  // namespace
}  // namespace jetsim::render
