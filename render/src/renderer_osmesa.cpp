// The only file that includes the OSMesa/GL headers. Legacy (compatibility-profile) GL: fixed-function
// lighting with client-side vertex arrays is the fastest path on llvmpipe for a scene of this size
// (stack-notes §7). Frame steps:
//   1. bind the multisampled FBO (colour RGBA8 + depth 24 / stencil 8) of the current size (MSAA only;
//      otherwise draw into the OSMesa buffer);
//   2. sky gradient, ground (stencil 1) with fog and grid, robot shadow (stencil-limited, blended once);
//   3. opaque shapes (batched: a few world-space arrays; legacy: one draw per shape), depth-tested lines,
//      translucent shapes back to front, markers and on-top lines;
//   4. resolve into the OSMesa colour buffer (MSAA: glBlitFramebuffer), glFinish, flip rows into the Image;
//   5. FXAA on the CPU (Antialias::Fxaa), then the text overlay, drawn on the CPU.
// Why batched + FXAA: docs/decisions/027-faster-frames.md.
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/render/font.hpp"
#include "jetsim/render/fxaa.hpp"
#include "jetsim/render/renderer.hpp"

namespace jetsim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Unindexed triangles with per-vertex normals, drawn with glDrawArrays.
struct Primitive {
  std::vector<float> v, n;
  void add(const Vec3& p, const Vec3& normal) {
    for (int i = 0; i < 3; ++i) {
      v.push_back(static_cast<float>(p[i]));
      n.push_back(static_cast<float>(normal[i]));
    }
  }
  void draw() const {
    glVertexPointer(3, GL_FLOAT, 0, v.data());
    glNormalPointer(GL_FLOAT, 0, n.data());
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size() / 3));
  }
};

Primitive makeBox() {
  Primitive p;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const Vec3 n = sign * Vec3::Unit(axis);
      const Vec3 u = Vec3::Unit((axis + 1) % 3), w = Vec3::Unit((axis + 2) % 3);
      const Vec3 c = 0.5 * n;
      Vec3 q[4] = {c - 0.5 * u - 0.5 * w, c + 0.5 * u - 0.5 * w, c + 0.5 * u + 0.5 * w, c - 0.5 * u + 0.5 * w};
      if (sign < 0) std::swap(q[1], q[3]);  // keep counter-clockwise seen from outside
      for (int i : {0, 1, 2, 0, 2, 3}) p.add(q[i], n);
    }
  return p;
}

Primitive makeSphere(int slices, int stacks) {
  Primitive p;
  auto at = [&](int i, int j) {
    const double th = kPi * j / stacks, ph = 2.0 * kPi * i / slices;
    return Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const Vec3 a = at(i, j), b = at(i, j + 1), c = at(i + 1, j + 1), d = at(i + 1, j);
      if (j > 0) {
        p.add(a, a);
        p.add(b, b);
        p.add(d, d);
      }
      if (j + 1 < stacks) {
        p.add(d, d);
        p.add(b, b);
        p.add(c, c);
      }
    }
  return p;
}

/// Unit cylinder (radius 1, z ∈ [−½, ½]); `caps` adds the end discs.
Primitive makeCylinder(int slices, bool caps) {
  Primitive p;
  for (int i = 0; i < slices; ++i) {
    const double a0 = 2.0 * kPi * i / slices, a1 = 2.0 * kPi * (i + 1) / slices;
    const Vec3 r0(std::cos(a0), std::sin(a0), 0.0), r1(std::cos(a1), std::sin(a1), 0.0);
    const Vec3 lo(0, 0, -0.5), hi(0, 0, 0.5);
    p.add(r0 + lo, r0);
    p.add(r1 + lo, r1);
    p.add(r1 + hi, r1);
    p.add(r0 + lo, r0);
    p.add(r1 + hi, r1);
    p.add(r0 + hi, r0);
    if (caps) {
      p.add(hi, Vec3::UnitZ());
      p.add(r0 + hi, Vec3::UnitZ());
      p.add(r1 + hi, Vec3::UnitZ());
      p.add(lo, -Vec3::UnitZ());
      p.add(r1 + lo, -Vec3::UnitZ());
      p.add(r0 + lo, -Vec3::UnitZ());
    }
  }
  return p;
}

/// Unit cone: base disc of radius 1 at z = 0, apex at z = 1.
Primitive makeCone(int slices) {
  Primitive p;
  const double k = 1.0 / std::sqrt(2.0);
  for (int i = 0; i < slices; ++i) {
    const double a0 = 2.0 * kPi * i / slices, a1 = 2.0 * kPi * (i + 1) / slices, am = 0.5 * (a0 + a1);
    const Vec3 r0(std::cos(a0), std::sin(a0), 0.0), r1(std::cos(a1), std::sin(a1), 0.0);
    // side normals for a 45° slope before scaling; GL_NORMALIZE fixes them under the shape's scale
    const Vec3 n0 = k * (r0 + Vec3::UnitZ()), n1 = k * (r1 + Vec3::UnitZ());
    const Vec3 nm = k * (Vec3(std::cos(am), std::sin(am), 0.0) + Vec3::UnitZ());
    p.add(r0, n0);
    p.add(r1, n1);
    p.add(Vec3::UnitZ(), nm);
    p.add(Vec3::Zero(), -Vec3::UnitZ());
    p.add(r1, -Vec3::UnitZ());
    p.add(r0, -Vec3::UnitZ());
  }
  return p;
}

/// Tessellations of the batched path: slices per revolution, chosen per shape by its size on screen.
constexpr int kLevels = 5;
constexpr int kSlices[kLevels] = {8, 12, 16, 24, 32};

/// The coarsest level whose polygon outline stays within 0.35 px of a circle of `radius_px` pixels.
int levelFor(double radius_px) {
  for (int i = 0; i < kLevels; ++i)
    if (radius_px * (1.0 - std::cos(kPi / kSlices[i])) <= 0.35) return i;
  return kLevels - 1;
}

/// Triangles of many shapes, already placed in the world: float positions, unit normals and RGBA8 colours,
/// drawn with one glDrawArrays instead of one per shape (each costs llvmpipe state validation; decision 027).
struct Batch {
  std::vector<float> v, n;
  std::vector<std::uint8_t> c;
  void clear() {
    v.clear();
    n.clear();
    c.clear();
  }
  bool empty() const { return v.empty(); }
  /// Appends `p` transformed by p ↦ A p + t, normals by N (then normalised), in one colour.
  void append(const std::vector<float>& pv, const std::vector<float>& pn, const Eigen::Matrix3f& A,
              const Eigen::Vector3f& t, const Eigen::Matrix3f& N, const std::uint8_t rgba[4]) {
    const std::size_t count = pv.size() / 3, base = v.size();
    v.resize(base + 3 * count);
    n.resize(base + 3 * count);
    c.resize(c.size() + 4 * count);
    std::uint8_t* col = c.data() + c.size() - 4 * count;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3f p = A * Eigen::Map<const Eigen::Vector3f>(pv.data() + 3 * i) + t;
      Eigen::Vector3f m = N * Eigen::Map<const Eigen::Vector3f>(pn.data() + 3 * i);
      const float len = m.norm();
      if (len > 0.0f) m /= len;
      Eigen::Map<Eigen::Vector3f>(v.data() + base + 3 * i) = p;
      Eigen::Map<Eigen::Vector3f>(n.data() + base + 3 * i) = m;
      std::memcpy(col + 4 * i, rgba, 4);
    }
  }
  void draw(bool with_normals_and_colours) const {
    if (v.empty()) return;
    glVertexPointer(3, GL_FLOAT, 0, v.data());
    if (with_normals_and_colours) {
      glEnableClientState(GL_COLOR_ARRAY);
      glNormalPointer(GL_FLOAT, 0, n.data());
      glColorPointer(4, GL_UNSIGNED_BYTE, 0, c.data());
    } else {
      glDisableClientState(GL_NORMAL_ARRAY);
    }
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(v.size() / 3));
    if (with_normals_and_colours)
      glDisableClientState(GL_COLOR_ARRAY);
    else
      glEnableClientState(GL_NORMAL_ARRAY);
  }
};

void loadMatrix(GLenum mode, const Mat4& M) {
  glMatrixMode(mode);
  glLoadMatrixd(M.data());  // Eigen is column-major like GL
}

void multPose(const SE3& X) {
  Mat4 M = Mat4::Identity();
  M.block<3, 3>(0, 0) = X.R;
  M.block<3, 1>(0, 3) = X.p;
  glMultMatrixd(M.data());
}

void color(const Rgba& c, double alpha_scale = 1.0) {
  glColor4d(c[0], c[1], c[2], c[3] * alpha_scale);
}

}  // namespace

void checkRenderSize(int width, int height, const std::string& where) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096)
    throwInputError(
        where, "image size " + std::to_string(width) + "x" + std::to_string(height) + " is outside 16x16 … 4096x4096");
}

struct Renderer::Impl {
  RenderSettings settings;
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;  // OSMesa colour buffer, rows bottom-up
  int w = 0, h = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  int samples = 1;
  std::string info;
  Primitive box, sphere, cylinder, tube, cone;
  // coarse versions for the shadow pass: the shadow is a flat dark silhouette, far below the robot
  Primitive sphere_lo, cylinder_lo, tube_lo, cone_lo;
  bool coarse = false;  // drawShapeGeometry uses the coarse primitives
  // batched path: unit primitives per tessellation level, and the frame's opaque solids by kind of draw
  Primitive sphere_lod[kLevels], cylinder_lod[kLevels], tube_lod[kLevels], cone_lod[kLevels];
  enum BatchBits { kUnlit = 1, kNoShadow = 2, kNoCull = 4 };
  Batch batches[8];
  FxaaScratch fxaa;
  std::vector<PixelRect> fxaa_regions;
  static constexpr GLuint kObjectBit = 2;  // stencil: 1 lit ground (0 under the shadow), 2 covered by an object
  std::vector<std::uint8_t> stencil, fxaa_mask;

  /// FXAA candidates (rows top to bottom): pixels next to an object's pixel or on a shadow's edge, read from
  /// the stencil inside the regions' bounding box. The open ground and its GL-smoothed grid are left alone.
  void findFxaaMask() {
    fxaa_mask.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
    if (fxaa_regions.empty()) return;
    PixelRect b = fxaa_regions.front();
    for (const PixelRect& r : fxaa_regions) {
      b.x0 = std::min(b.x0, r.x0);
      b.y0 = std::min(b.y0, r.y0);
      b.x1 = std::max(b.x1, r.x1);
      b.y1 = std::max(b.y1, r.y1);
    }
    const int bw = b.x1 - b.x0, bh = b.y1 - b.y0;
    stencil.resize(static_cast<std::size_t>(bw) * static_cast<std::size_t>(bh));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(b.x0, h - b.y1, bw, bh, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, stencil.data());
    auto at = [&](int x, int y) {  // stencil of image pixel (x, y), clamped to the box
      x = std::clamp(x, b.x0, b.x1 - 1);
      y = std::clamp(y, b.y0, b.y1 - 1);
      return stencil[static_cast<std::size_t>(b.y1 - 1 - y) * static_cast<std::size_t>(bw) +
                     static_cast<std::size_t>(x - b.x0)];
    };
    for (int y = b.y0; y < b.y1; ++y)
      for (int x = b.x0; x < b.x1; ++x) {
        const std::uint8_t c = at(x, y), n = at(x, y - 1), sv = at(x, y + 1), e = at(x + 1, y), wv = at(x - 1, y);
        const bool object =
            ((c | n | sv | e | wv | at(x - 1, y - 1) | at(x + 1, y - 1) | at(x - 1, y + 1) | at(x + 1, y + 1)) &
             kObjectBit) != 0;
        const bool shadow_edge = ((c ^ n) | (c ^ sv) | (c ^ e) | (c ^ wv)) & 1;
        if (object || shadow_edge) fxaa_mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + x] = 1;
      }
  }

  explicit Impl(RenderSettings s) : settings(s) {
    ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!ctx) throw std::runtime_error("render: OSMesaCreateContextExt failed (is libOSMesa installed?)");
    box = makeBox();
    sphere = makeSphere(24, 14);
    cylinder = makeCylinder(24, true);
    tube = makeCylinder(24, false);
    cone = makeCone(24);
    sphere_lo = makeSphere(10, 6);
    cylinder_lo = makeCylinder(10, true);
    tube_lo = makeCylinder(10, false);
    cone_lo = makeCone(10);
    for (int i = 0; i < kLevels; ++i) {
      sphere_lod[i] = makeSphere(kSlices[i], kSlices[i] / 2 + 2);
      cylinder_lod[i] = makeCylinder(kSlices[i], true);
      tube_lod[i] = makeCylinder(kSlices[i], false);
      cone_lod[i] = makeCone(kSlices[i]);
    }
  }
  ~Impl() {
    if (ctx) {
      if (fbo && OSMesaGetCurrentContext() == ctx) {
        glDeleteFramebuffers(1, &fbo);
        glDeleteRenderbuffers(1, &color_rb);
        glDeleteRenderbuffers(1, &depth_rb);
      }
      OSMesaDestroyContext(ctx);
    }
  }

  void makeCurrent(int width, int height) {
    const bool resized = width != w || height != h;
    if (resized) buffer.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4u, 0);
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw std::runtime_error("render: OSMesaMakeCurrent failed");
    if (info.empty())
      info = std::string(reinterpret_cast<const char*>(glGetString(GL_RENDERER))) + ", " +
             reinterpret_cast<const char*>(glGetString(GL_VERSION));
    if (resized) {
      w = width;
      h = height;
      setupFramebuffer();
    }
  }

  void setupFramebuffer() {
    if (fbo) {
      glDeleteFramebuffers(1, &fbo);
      glDeleteRenderbuffers(1, &color_rb);
      glDeleteRenderbuffers(1, &depth_rb);
      fbo = 0;
    }
    samples = 1;
    if (settings.antialias != Antialias::Msaa) return;
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const int want = std::min(settings.msaa_samples, static_cast<int>(max_samples));
    if (want < 2) return;
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &color_rb);
    glGenRenderbuffers(1, &depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, want, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, want, GL_DEPTH24_STENCIL8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE) {
      samples = want;
    } else {  // draw straight into the OSMesa buffer, without anti-aliasing
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      glDeleteFramebuffers(1, &fbo);
      glDeleteRenderbuffers(1, &color_rb);
      glDeleteRenderbuffers(1, &depth_rb);
      fbo = 0;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void drawShapeGeometry(const Shape& s) const {
    const Primitive& sphere = coarse ? sphere_lo : this->sphere;
    const Primitive& cylinder = coarse ? cylinder_lo : this->cylinder;
    const Primitive& tube = coarse ? tube_lo : this->tube;
    const Primitive& cone = coarse ? cone_lo : this->cone;
    glPushMatrix();
    multPose(s.X_WS);
    switch (s.kind) {
      case Shape::Kind::Box:
        glScaled(s.size.x(), s.size.y(), s.size.z());
        box.draw();
        break;
      case Shape::Kind::Cylinder:
        glScaled(s.size.x(), s.size.y(), s.size.z());
        cylinder.draw();
        break;
      case Shape::Kind::Sphere:
        glScaled(s.size.x(), s.size.y(), s.size.z());
        sphere.draw();
        break;
      case Shape::Kind::Capsule: {
        const double r = s.size.x(), half = 0.5 * s.size.z();
        glPushMatrix();
        glScaled(r, r, s.size.z());
        tube.draw();
        glPopMatrix();
        for (double z : {-half, half}) {
          glPushMatrix();
          glTranslated(0.0, 0.0, z);
          glScaled(r, r, r);
          sphere.draw();
          glPopMatrix();
        }
        break;
      }
      case Shape::Kind::Cone:
        glScaled(s.size.x(), s.size.y(), s.size.z());
        cone.draw();
        break;
      case Shape::Kind::Mesh:
        if (s.mesh) {
          glScaled(s.size.x(), s.size.y(), s.size.z());
          glVertexPointer(3, GL_FLOAT, 0, s.mesh->positions.data());
          glNormalPointer(GL_FLOAT, 0, s.mesh->normals.data());
          glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(s.mesh->positions.size() / 3));
        }
        break;
    }
    glPopMatrix();
  }

  /// Sorts the scene's opaque solids into the batches, placed in the world, each tessellated for its size
  /// on screen (a deterministic function of the scene, the camera and the image height).
  void buildBatches(const Scene& scene, const Camera& camera) {
    for (Batch& b : batches) b.clear();
    const Vec3 forward = (camera.target - camera.eye).normalized();
    const double focal_px = 0.5 * h / std::tan(0.5 * camera.fov_y_deg * kPi / 180.0);
    for (const Shape& s : scene.shapes) {
      if (s.layer != Shape::Layer::Opaque) continue;
      if (s.kind == Shape::Kind::Mesh && !s.mesh) continue;
      const int bits = (s.lit ? 0 : kUnlit) | (s.casts_shadow ? 0 : kNoShadow) |
                       (s.kind == Shape::Kind::Mesh ? kNoCull : 0);  // mesh files do not always wind consistently
      Batch& batch = batches[bits];
      std::uint8_t rgba[4];
      for (int k = 0; k < 4; ++k)
        rgba[k] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(s.rgba[k], 0.0, 1.0)));
      const Eigen::Matrix3f R = s.X_WS.R.cast<float>();
      const Eigen::Vector3f p = s.X_WS.p.cast<float>();
      const double depth = std::max(camera.near_m, (s.X_WS.p - camera.eye).dot(forward));
      auto level = [&](double radius) { return levelFor(radius * focal_px / depth); };
      auto place = [&](const Primitive& prim, const Vec3& scale, const Vec3& offset) {
        const Eigen::Vector3f sc = scale.cast<float>();
        const Eigen::Vector3f inv = scale.cwiseMax(1e-9).cwiseInverse().cast<float>();
        batch.append(prim.v, prim.n, R * sc.asDiagonal(), p + R * offset.cast<float>(), R * inv.asDiagonal(), rgba);
      };
      switch (s.kind) {
        case Shape::Kind::Box:
          place(box, s.size, Vec3::Zero());
          break;
        case Shape::Kind::Cylinder:
          place(cylinder_lod[level(std::max(s.size.x(), s.size.y()))], s.size, Vec3::Zero());
          break;
        case Shape::Kind::Sphere:
          place(sphere_lod[level(s.size.maxCoeff())], s.size, Vec3::Zero());
          break;
        case Shape::Kind::Capsule: {
          const double r = s.size.x(), half = 0.5 * s.size.z();
          const int l = level(r);
          place(tube_lod[l], Vec3(r, r, s.size.z()), Vec3::Zero());
          for (double z : {-half, half}) place(sphere_lod[l], Vec3::Constant(r), Vec3(0.0, 0.0, z));
          break;
        }
        case Shape::Kind::Cone:
          place(cone_lod[level(std::max(s.size.x(), s.size.y()))], s.size, Vec3::Zero());
          break;
        case Shape::Kind::Mesh: {
          const Eigen::Vector3f sc = s.size.cast<float>();
          const Eigen::Vector3f inv = s.size.cwiseMax(1e-9).cwiseInverse().cast<float>();
          batch.append(s.mesh->positions, s.mesh->normals, R * sc.asDiagonal(), p, R * inv.asDiagonal(), rgba);
        } break;
      }
    }
  }

  /// Screen boxes of every shape (bounding sphere) and of its shadow on the ground: FXAA filters only these,
  /// the grid and the lines being smoothed by GL itself (filtering the whole frame costs 3× more; decision 027).
  void findFxaaRegions(const Scene& scene, const Camera& camera) {
    fxaa_regions.clear();
    const Vec3 forward = (camera.target - camera.eye).normalized();
    const double focal_px = 0.5 * h / std::tan(0.5 * camera.fov_y_deg * kPi / 180.0);
    bool whole = false;
    auto add = [&](const Vec3& c, double r) {
      const double depth = (c - camera.eye).dot(forward);
      const std::optional<Vec2> p = camera.project(c, w, h);
      if (depth - r <= camera.near_m || !p) {
        whole = true;
        return;
      }
      // 1.4: an off-axis sphere projects to an ellipse up to 1/cos² of the half field of view longer
      const double rp = 1.4 * r * focal_px / (depth - r) + 2.0;
      PixelRect b{static_cast<int>(std::floor(p->x() - rp)), static_cast<int>(std::floor(p->y() - rp)),
                  static_cast<int>(std::ceil(p->x() + rp)) + 1, static_cast<int>(std::ceil(p->y() + rp)) + 1};
      b.x0 = std::max(b.x0, 0);
      b.y0 = std::max(b.y0, 0);
      b.x1 = std::min(b.x1, w);
      b.y1 = std::min(b.y1, h);
      if (b.x0 < b.x1 && b.y0 < b.y1) fxaa_regions.push_back(b);
    };
    const Vec3 L = scene.sun_W.normalized();
    const bool shadows = scene.ground.enabled && scene.ground.shadow && L.z() >= 0.05;
    for (const Shape& s : scene.shapes) {
      Vec3 c = s.X_WS.p;
      double r = 0.0;
      switch (s.kind) {
        case Shape::Kind::Box:
          r = 0.5 * s.size.norm();
          break;
        case Shape::Kind::Cylinder:
          r = std::hypot(std::max(s.size.x(), s.size.y()), 0.5 * s.size.z());
          break;
        case Shape::Kind::Sphere:
          r = s.size.maxCoeff();
          break;
        case Shape::Kind::Capsule:
          r = s.size.x() + 0.5 * s.size.z();
          break;
        case Shape::Kind::Cone:
          c = s.X_WS.act(Vec3(0.0, 0.0, 0.5 * s.size.z()));
          r = std::hypot(std::max(s.size.x(), s.size.y()), 0.5 * s.size.z());
          break;
        case Shape::Kind::Mesh:
          if (!s.mesh) continue;
          c = s.X_WS.act(0.5 * (s.mesh->min + s.mesh->max).cwiseProduct(s.size));
          r = 0.5 * (s.mesh->max - s.mesh->min).cwiseProduct(s.size).norm();
          break;
      }
      add(c, r);
      // the shadow of the bounding sphere (with its penumbra) lies within this of the centre's projection
      const double height = c.z() - scene.ground.z;
      if (shadows && s.layer == Shape::Layer::Opaque && s.casts_shadow && height > 0.0)
        add(c - (height / L.z()) * L,
            (r + 1.2 * height * std::tan(scene.ground.shadow_softness_rad)) / (L.z() * L.z()));
      if (whole) break;
    }
    if (whole) fxaa_regions.assign(1, PixelRect{0, 0, w, h});
  }

  void drawBatches(bool unlit) const {
    if (unlit)
      glDisable(GL_LIGHTING);
    else
      glEnable(GL_LIGHTING);
    for (int bits = 0; bits < 8; ++bits) {
      if (((bits & kUnlit) != 0) != unlit || batches[bits].empty()) continue;
      if (bits & kNoCull) glDisable(GL_CULL_FACE);
      batches[bits].draw(true);
      if (bits & kNoCull) glEnable(GL_CULL_FACE);
    }
  }

  void drawShape(const Shape& s) const {
    if (s.lit)
      glEnable(GL_LIGHTING);
    else
      glDisable(GL_LIGHTING);
    color(s.rgba);
    drawShapeGeometry(s);
  }

  void drawLines(const Lines& l, double px_scale) const {
    if (l.points.size() < 2) return;
    glDisable(GL_LIGHTING);
    if (smoothLines()) glEnable(GL_LINE_SMOOTH);
    glLineWidth(static_cast<GLfloat>(std::max(1.0, l.width_px * px_scale)));
    color(l.rgba);
    glBegin(l.strip ? GL_LINE_STRIP : GL_LINES);
    for (const Vec3& p : l.points) glVertex3d(p.x(), p.y(), p.z());
    glEnd();
    glDisable(GL_LINE_SMOOTH);
  }

  /// With FXAA, lines are anti-aliased by GL (coverage blended): FXAA does not filter the open ground.
  bool smoothLines() const { return settings.antialias == Antialias::Fxaa; }

  void drawSky(const Scene& scene) const {
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_LIGHTING);
    glDisable(GL_FOG);
    glBegin(GL_QUADS);
    color(scene.sky_horizon);
    glVertex2d(-1, -1);
    glVertex2d(1, -1);
    color(scene.sky_top);
    glVertex2d(1, 1);
    glVertex2d(-1, 1);
    glEnd();
    glEnable(GL_DEPTH_TEST);
  }

  void setupLights(const Scene& scene) const {
    // Directional lights are given in world axes: the modelview holds only the view here.
    // soft shading: a sky-tinted ambient, a strong fill and a ground bounce keep the shaded side readable
    const GLfloat ambient[] = {0.36f, 0.37f, 0.41f, 1.0f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
    const Vec3 s = scene.sun_W.normalized();
    const GLfloat sun_pos[] = {static_cast<GLfloat>(s.x()), static_cast<GLfloat>(s.y()), static_cast<GLfloat>(s.z()),
                               0.0f};
    const GLfloat sun_diffuse[] = {0.72f, 0.70f, 0.66f, 1.0f}, sun_specular[] = {0.40f, 0.40f, 0.40f, 1.0f};
    const GLfloat zero[] = {0.0f, 0.0f, 0.0f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, sun_pos);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, sun_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, sun_specular);
    glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
    const Vec3 f = Vec3(-s.x(), -s.y(), 0.15).normalized();  // fill from the other side, low
    const GLfloat fill_pos[] = {static_cast<GLfloat>(f.x()), static_cast<GLfloat>(f.y()), static_cast<GLfloat>(f.z()),
                                0.0f};
    const GLfloat fill_diffuse[] = {0.40f, 0.42f, 0.47f, 1.0f};
    glLightfv(GL_LIGHT1, GL_POSITION, fill_pos);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, zero);
    glLightfv(GL_LIGHT1, GL_AMBIENT, zero);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    const GLfloat bounce_pos[] = {0.0f, 0.0f, -1.0f, 0.0f}, bounce_diffuse[] = {0.17f, 0.18f, 0.17f, 1.0f};
    glLightfv(GL_LIGHT2, GL_POSITION, bounce_pos);  // light from the ground, below
    glLightfv(GL_LIGHT2, GL_DIFFUSE, bounce_diffuse);
    glLightfv(GL_LIGHT2, GL_SPECULAR, zero);
    glLightfv(GL_LIGHT2, GL_AMBIENT, zero);
    glEnable(GL_LIGHT2);
    const GLfloat spec[] = {0.25f, 0.25f, 0.25f, 1.0f};  // broad, soft highlights
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, spec);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 24.0f);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    glEnable(GL_NORMALIZE);
    glShadeModel(GL_SMOOTH);
  }

  void drawGround(const Scene& scene, double px_scale) const {
    const Ground& g = scene.ground;
    const double e = g.extent;
    const double cx = scene.focus.x(), cy = scene.focus.y();
    // fog hides the far edge of the plane in the horizon colour
    const GLfloat fog[] = {static_cast<GLfloat>(scene.sky_horizon[0]), static_cast<GLfloat>(scene.sky_horizon[1]),
                           static_cast<GLfloat>(scene.sky_horizon[2]), 1.0f};
    glFogi(GL_FOG_MODE, GL_LINEAR);
    glFogfv(GL_FOG_COLOR, fog);
    glFogf(GL_FOG_START, static_cast<GLfloat>(0.25 * e));
    glFogf(GL_FOG_END, static_cast<GLfloat>(0.9 * e));
    glEnable(GL_FOG);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 2.0f);  // grid and shadow sit on the plane without z-fighting
    glEnable(GL_LIGHTING);
    color(g.color);
    glNormal3d(0, 0, 1);
    // a few strips rather than one quad so that per-vertex lighting and fog vary smoothly
    constexpr int kN = 8;
    glBegin(GL_QUADS);
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) {
        const double x0 = cx - e + 2 * e * i / kN, x1 = cx - e + 2 * e * (i + 1) / kN;
        const double y0 = cy - e + 2 * e * j / kN, y1 = cy - e + 2 * e * (j + 1) / kN;
        glVertex3d(x0, y0, g.z);
        glVertex3d(x1, y0, g.z);
        glVertex3d(x1, y1, g.z);
        glVertex3d(x0, y1, g.z);
      }
    glEnd();
    glDisable(GL_POLYGON_OFFSET_FILL);
    glStencilFunc(GL_ALWAYS, 0, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    if (g.grid_spacing > 0.0) {
      glDisable(GL_LIGHTING);
      glLineWidth(static_cast<GLfloat>(std::max(1.0, px_scale)));
      color(g.grid_color);
      // grid lines only where the fog still lets them show
      const double d = g.grid_spacing, ge = 0.6 * e;
      const double x_start = std::ceil((cx - ge) / d) * d, y_start = std::ceil((cy - ge) / d) * d;
      if (smoothLines()) {
        glEnable(GL_LINE_SMOOTH);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      }
      glBegin(GL_LINES);
      for (double x = x_start; x <= cx + ge; x += d) {
        glVertex3d(x, cy - ge, g.z);
        glVertex3d(x, cy + ge, g.z);
      }
      for (double y = y_start; y <= cy + ge; y += d) {
        glVertex3d(cx - ge, y, g.z);
        glVertex3d(cx + ge, y, g.z);
      }
      glEnd();
      glDisable(GL_LINE_SMOOTH);
      glDisable(GL_BLEND);
    }
    glDisable(GL_FOG);
  }

  /// The casters' silhouette projected onto the ground along the sun, darkening each ground pixel once (stencil);
  /// then a lighter penumbra from three sun directions `shadow_softness_rad` off the sun, outside the core.
  void drawShadow(const Scene& scene) {
    const Vec3 L = scene.sun_W.normalized();
    if (L.z() < 0.05) return;
    const double z0 = scene.ground.z;
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_ZERO);  // darken each ground pixel once
    glDepthMask(GL_FALSE);
    const Rgba& c = scene.ground.shadow_color;
    const double soft = scene.ground.shadow_softness_rad;
    const Vec3 u = L.cross(std::abs(L.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).normalized(), v = L.cross(u);
    for (int pass = 0; pass < (soft > 0.0 ? 4 : 1); ++pass) {
      const double phi = 2.0 * kPi * (pass - 1) / 3.0;
      const Vec3 d = pass == 0 ? L : (L + std::tan(soft) * (std::cos(phi) * u + std::sin(phi) * v)).normalized();
      if (d.z() < 0.05) continue;
      glColor4d(c[0], c[1], c[2], pass == 0 ? c[3] : 0.5 * c[3]);
      // p' = p − ((p_z − z0) / d_z) d: projection onto the plane along the light direction
      Mat4 P = Mat4::Identity();
      P(0, 2) = -d.x() / d.z();
      P(0, 3) = d.x() / d.z() * z0;
      P(1, 2) = -d.y() / d.z();
      P(1, 3) = d.y() / d.z() * z0;
      P(2, 2) = 0.0;
      P(2, 3) = z0;
      glPushMatrix();
      glMultMatrixd(P.data());
      if (settings.batched) {
        for (int bits = 0; bits < 8; ++bits)
          if (!(bits & kNoShadow)) batches[bits].draw(false);
      } else {
        coarse = true;
        for (const Shape& s : scene.shapes)
          if (s.layer == Shape::Layer::Opaque && s.casts_shadow) drawShapeGeometry(s);
        coarse = false;
      }
      glPopMatrix();
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_BLEND);
  }

  void draw(const Scene& scene, const Camera& camera) {
    const double px_scale = h / 480.0;
    glViewport(0, 0, w, h);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClearStencil(0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    drawSky(scene);

    loadMatrix(GL_PROJECTION, camera.projection(static_cast<double>(w) / static_cast<double>(h)));
    loadMatrix(GL_MODELVIEW, camera.view());
    setupLights(scene);
    if (settings.batched) buildBatches(scene, camera);

    if (scene.ground.enabled) {
      drawGround(scene, px_scale);
      if (scene.ground.shadow) drawShadow(scene);
    }
    if (settings.antialias == Antialias::Fxaa) {  // stencil bit 2 marks what objects cover: FXAA filters near them
      glEnable(GL_STENCIL_TEST);
      glStencilMask(kObjectBit);
      glStencilFunc(GL_ALWAYS, kObjectBit, kObjectBit);
      glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    }

    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    if (settings.batched) {
      glDisable(GL_NORMALIZE);  // the batches' normals are unit and the modelview is rigid
      drawBatches(false);
      drawBatches(true);
      glEnable(GL_NORMALIZE);
    } else {
      for (const Shape& s : scene.shapes) {
        if (s.layer != Shape::Layer::Opaque) continue;
        if (s.kind == Shape::Kind::Mesh) glDisable(GL_CULL_FACE);  // mesh files do not always wind consistently
        drawShape(s);
        if (s.kind == Shape::Kind::Mesh) glEnable(GL_CULL_FACE);
      }
    }
    glDisable(GL_CULL_FACE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    for (const Lines& l : scene.lines)
      if (!l.on_top) drawLines(l, px_scale);

    // translucent shapes back to front (ties keep scene order: deterministic)
    std::vector<std::pair<double, const Shape*>> translucent;
    for (const Shape& s : scene.shapes)
      if (s.layer == Shape::Layer::Translucent) translucent.push_back({-(s.X_WS.p - camera.eye).squaredNorm(), &s});
    std::stable_sort(translucent.begin(), translucent.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    glDepthMask(GL_FALSE);
    glEnable(GL_CULL_FACE);
    for (const auto& [d, s] : translucent) {
      glCullFace(GL_FRONT);  // inner (back) faces first, then the front: a convex shape blends in order
      drawShape(*s);
      glCullFace(GL_BACK);
      drawShape(*s);
    }
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);

    glDisable(GL_DEPTH_TEST);
    for (const Shape& s : scene.shapes)
      if (s.layer == Shape::Layer::Marker) drawShape(s);
    for (const Lines& l : scene.lines)
      if (l.on_top) drawLines(l, px_scale);
    glEnable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_STENCIL_TEST);
    glStencilMask(0xFF);
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
  }

  void drawOverlay(const Scene& scene, Image& out) const {
    if (scene.overlay.empty()) return;
    const int scale = std::max(1, out.height / 240);
    const int line = kLineAdvance * scale, pad = 4 * scale;
    int width = 0;
    for (const TextLine& t : scene.overlay) width = std::max(width, textWidth(t.text, scale));
    darkenRect(out, pad / 2, pad / 2, width + 2 * pad, static_cast<int>(scene.overlay.size()) * line + pad, 0.55);
    int y = pad;
    for (const TextLine& t : scene.overlay) {
      unsigned char rgb[3];
      for (int c = 0; c < 3; ++c)
        rgb[c] = static_cast<unsigned char>(std::lround(255.0 * std::clamp(t.rgba[c], 0.0, 1.0)));
      drawText(out, pad + pad / 2, y, t.text, rgb, scale);
      y += line;
    }
  }
};

Renderer::Renderer(RenderSettings settings) : impl_(std::make_unique<Impl>(settings)) {}
Renderer::~Renderer() = default;

std::string Renderer::info() const {
  return impl_->info;
}
int Renderer::samples() const {
  return impl_->samples;
}
const RenderSettings& Renderer::settings() const {
  return impl_->settings;
}

Image Renderer::render(const Scene& scene, const Camera& camera, int width, int height) {
  Image out;
  render(scene, camera, width, height, out);
  return out;
}

void Renderer::render(const Scene& scene, const Camera& camera, int width, int height, Image& out) {
  checkRenderSize(width, height, "render");
  Impl& m = *impl_;
  m.makeCurrent(width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  m.draw(scene, camera);
  if (m.fbo) {  // resolve the samples into the OSMesa buffer
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  // OSMesa copies into the user buffer when the window-system framebuffer is bound at glFinish.
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (m.settings.antialias == Antialias::Fxaa) {
    m.findFxaaRegions(scene, camera);
    m.findFxaaMask();
  }
  glFinish();
  out.resize(width, height);
  const std::size_t row = static_cast<std::size_t>(width) * 4u;
  for (int y = 0; y < height; ++y)
    std::memcpy(out.rgba.data() + static_cast<std::size_t>(y) * row,
                m.buffer.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
  for (std::size_t i = 3; i < out.rgba.size(); i += 4) out.rgba[i] = 255;
  if (m.settings.antialias == Antialias::Fxaa)  // before the overlay: crisp text
    applyFxaa(out, m.fxaa, FxaaSettings{}, &m.fxaa_regions, &m.fxaa_mask);
  m.drawOverlay(scene, out);
}

}  // namespace jetsim::render
