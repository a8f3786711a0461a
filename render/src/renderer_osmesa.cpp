// The only file that includes the OSMesa/GL headers. Legacy (compatibility-profile) GL: fixed-function
// lighting with client-side vertex arrays is the fastest path on llvmpipe for a scene of this size
// (stack-notes §7). Frame steps:
//   1. bind the multisampled FBO (colour RGBA8 + depth 24 / stencil 8) of the current size;
//   2. sky gradient, ground (stencil 1) with fog and grid, robot shadow (stencil-limited, blended once);
//   3. opaque shapes, depth-tested lines, translucent shapes back to front, markers and on-top lines;
//   4. resolve into the OSMesa colour buffer (glBlitFramebuffer), glFinish, flip rows into the Image;
//   5. the text overlay, drawn on the CPU.
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/render/font.hpp"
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
    glLineWidth(static_cast<GLfloat>(std::max(1.0, l.width_px * px_scale)));
    color(l.rgba);
    glBegin(l.strip ? GL_LINE_STRIP : GL_LINES);
    for (const Vec3& p : l.points) glVertex3d(p.x(), p.y(), p.z());
    glEnd();
  }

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
    const GLfloat ambient[] = {0.28f, 0.29f, 0.31f, 1.0f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
    const Vec3 s = scene.sun_W.normalized();
    const GLfloat sun_pos[] = {static_cast<GLfloat>(s.x()), static_cast<GLfloat>(s.y()), static_cast<GLfloat>(s.z()),
                               0.0f};
    const GLfloat sun_diffuse[] = {0.80f, 0.78f, 0.74f, 1.0f}, sun_specular[] = {0.45f, 0.45f, 0.45f, 1.0f};
    const GLfloat zero[] = {0.0f, 0.0f, 0.0f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, sun_pos);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, sun_diffuse);
    glLightfv(GL_LIGHT0, GL_SPECULAR, sun_specular);
    glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
    const Vec3 f = Vec3(-s.x(), -s.y(), 0.35).normalized();  // fill from the other side, low
    const GLfloat fill_pos[] = {static_cast<GLfloat>(f.x()), static_cast<GLfloat>(f.y()), static_cast<GLfloat>(f.z()),
                                0.0f};
    const GLfloat fill_diffuse[] = {0.30f, 0.32f, 0.36f, 1.0f};
    glLightfv(GL_LIGHT1, GL_POSITION, fill_pos);
    glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
    glLightfv(GL_LIGHT1, GL_SPECULAR, zero);
    glLightfv(GL_LIGHT1, GL_AMBIENT, zero);
    glEnable(GL_LIGHT0);
    glEnable(GL_LIGHT1);
    const GLfloat spec[] = {0.35f, 0.35f, 0.35f, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, spec);
    glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 40.0f);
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
    }
    glDisable(GL_FOG);
  }

  void drawShadow(const Scene& scene) {
    const Vec3 L = scene.sun_W.normalized();
    if (L.z() < 0.05) return;
    const double z0 = scene.ground.z;
    // p' = p − ((p_z − z0) / L_z) L: projection onto the plane along the light direction
    Mat4 P = Mat4::Identity();
    P(0, 2) = -L.x() / L.z();
    P(0, 3) = L.x() / L.z() * z0;
    P(1, 2) = -L.y() / L.z();
    P(1, 3) = L.y() / L.z() * z0;
    P(2, 2) = 0.0;
    P(2, 3) = z0;
    glPushMatrix();
    glMultMatrixd(P.data());
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_EQUAL, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_ZERO);  // darken each ground pixel once
    glDepthMask(GL_FALSE);
    glColor4d(0.0, 0.0, 0.0, 0.38);
    coarse = true;
    for (const Shape& s : scene.shapes)
      if (s.layer == Shape::Layer::Opaque && s.casts_shadow) drawShapeGeometry(s);
    coarse = false;
    glDepthMask(GL_TRUE);
    glDisable(GL_STENCIL_TEST);
    glDisable(GL_BLEND);
    glPopMatrix();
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

    if (scene.ground.enabled) {
      drawGround(scene, px_scale);
      if (scene.ground.shadow) drawShadow(scene);
    }

    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    for (const Shape& s : scene.shapes) {
      if (s.layer != Shape::Layer::Opaque) continue;
      if (s.kind == Shape::Kind::Mesh) glDisable(GL_CULL_FACE);  // mesh files do not always wind consistently
      drawShape(s);
      if (s.kind == Shape::Kind::Mesh) glEnable(GL_CULL_FACE);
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
  glFinish();
  out.resize(width, height);
  const std::size_t row = static_cast<std::size_t>(width) * 4u;
  for (int y = 0; y < height; ++y)
    std::memcpy(out.rgba.data() + static_cast<std::size_t>(y) * row,
                m.buffer.data() + static_cast<std::size_t>(height - 1 - y) * row, row);
  for (std::size_t i = 3; i < out.rgba.size(); i += 4) out.rgba[i] = 255;
  m.drawOverlay(scene, out);
}

}  // namespace jetsim::render
