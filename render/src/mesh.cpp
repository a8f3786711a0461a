#include "jetsim/render/mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "jetsim/common/error.hpp"

namespace jetsim::render {

namespace fs = std::filesystem;

namespace {

void addTriangle(TriangleMesh& m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3* na, const Vec3* nb,
                 const Vec3* nc) {
  Vec3 n = (b - a).cross(c - a);
  n = n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3(Vec3::UnitZ());
  const Vec3* p[3] = {&a, &b, &c};
  const Vec3* nn[3] = {na ? na : &n, nb ? nb : &n, nc ? nc : &n};
  for (int i = 0; i < 3; ++i) {
    for (int d = 0; d < 3; ++d) {
      m.positions.push_back(static_cast<float>((*p[i])[d]));
      m.normals.push_back(static_cast<float>((*nn[i])[d]));
    }
  }
}

void finish(TriangleMesh& m, const std::string& path) {
  if (m.positions.empty()) throwInputError(path, "the mesh has no triangles");
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (std::size_t i = 0; i < m.positions.size(); i += 3) {
    const Vec3 p(m.positions[i], m.positions[i + 1], m.positions[i + 2]);
    if (!p.allFinite()) throwInputError(path, "the mesh has non-finite coordinates");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  m.min = lo;
  m.max = hi;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path, "cannot open the mesh file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TriangleMesh parseAsciiStl(const std::string& text, const std::string& path) {
  TriangleMesh m;
  std::istringstream in(text);
  std::string word;
  std::vector<Vec3> v;
  while (in >> word) {
    if (word == "vertex") {
      Vec3 p;
      if (!(in >> p.x() >> p.y() >> p.z())) throwInputError(path, "malformed 'vertex' line in ASCII STL");
      v.push_back(p);
    } else if (word == "endfacet") {
      if (v.size() != 3) throwInputError(path, "an ASCII STL facet does not have 3 vertices");
      addTriangle(m, v[0], v[1], v[2], nullptr, nullptr, nullptr);
      v.clear();
    }
  }
  return m;
}

}  // namespace

TriangleMesh loadStl(const std::string& path) {
  const std::string data = readAll(path);
  // Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. ASCII files start with "solid" but
  // some binary exporters write "solid" too, so the size check decides.
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50ull * n) {
      TriangleMesh m;
      m.positions.reserve(9ull * n);
      m.normals.reserve(9ull * n);
      for (std::uint32_t t = 0; t < n; ++t) {
        float f[12];
        std::memcpy(f, data.data() + 84 + 50ull * t, sizeof f);
        const Vec3 a(f[3], f[4], f[5]), b(f[6], f[7], f[8]), c(f[9], f[10], f[11]);
        addTriangle(m, a, b, c, nullptr, nullptr, nullptr);
      }
      finish(m, path);
      return m;
    }
  }
  if (data.rfind("solid", 0) != 0) throwInputError(path, "neither a binary nor an ASCII STL file");
  TriangleMesh m = parseAsciiStl(data, path);
  finish(m, path);
  return m;
}

TriangleMesh loadObj(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwInputError(path, "cannot open the mesh file");
  std::vector<Vec3> v, vn;
  TriangleMesh m;
  std::string line;
  int line_no = 0;
  // One face corner: position index and optional normal index (0-based; -1 when absent).
  auto corner = [&](const std::string& tok, int& pi, int& ni) {
    auto index = [&](const std::string& s, std::size_t count) {
      const long k = std::strtol(s.c_str(), nullptr, 10);
      const long i = k < 0 ? static_cast<long>(count) + k : k - 1;
      if (k == 0 || i < 0 || i >= static_cast<long>(count))
        throwInputError(path + ":" + std::to_string(line_no), "face index '" + s + "' out of range");
      return static_cast<int>(i);
    };
    const std::size_t s1 = tok.find('/');
    pi = index(tok.substr(0, s1), v.size());
    ni = -1;
    if (s1 == std::string::npos) return;
    const std::size_t s2 = tok.find('/', s1 + 1);
    if (s2 != std::string::npos && s2 + 1 < tok.size()) ni = index(tok.substr(s2 + 1), vn.size());
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string kind;
    if (!(ls >> kind)) continue;
    if (kind == "v" || kind == "vn") {
      Vec3 p;
      if (!(ls >> p.x() >> p.y() >> p.z()))
        throwInputError(path + ":" + std::to_string(line_no), "expected three numbers after '" + kind + "'");
      (kind == "v" ? v : vn).push_back(kind == "vn" && p.norm() > 0 ? Vec3(p.normalized()) : p);
    } else if (kind == "f") {
      std::vector<int> pis, nis;
      for (std::string tok; ls >> tok;) {
        int pi = 0, ni = 0;
        corner(tok, pi, ni);
        pis.push_back(pi);
        nis.push_back(ni);
      }
      if (pis.size() < 3) throwInputError(path + ":" + std::to_string(line_no), "a face needs 3 or more vertices");
      const bool has_n = std::all_of(nis.begin(), nis.end(), [](int i) { return i >= 0; });
      for (std::size_t k = 1; k + 1 < pis.size(); ++k)
        addTriangle(m, v[pis[0]], v[pis[k]], v[pis[k + 1]], has_n ? &vn[nis[0]] : nullptr,
                    has_n ? &vn[nis[k]] : nullptr, has_n ? &vn[nis[k + 1]] : nullptr);
    }
  }
  finish(m, path);
  return m;
}

TriangleMesh loadMesh(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".stl") return loadStl(path);
  if (ext == ".obj") return loadObj(path);
  throwInputError(path, "unsupported mesh format '" + ext + "' (supported: .stl, .obj)");
}

std::optional<std::string> resolveMeshUri(const std::string& uri, const std::string& urdf_path) {
  auto exists = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
  };
  const fs::path urdf_dir = fs::absolute(fs::path(urdf_path)).parent_path();
  if (uri.rfind("file://", 0) == 0) {
    const fs::path p = uri.substr(7);
    if (exists(p)) return p.string();
    return std::nullopt;
  }
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest_with_pkg = uri.substr(10);
    const std::size_t slash = rest_with_pkg.find('/');
    const std::string rest = slash == std::string::npos ? rest_with_pkg : rest_with_pkg.substr(slash + 1);
    std::vector<fs::path> roots;
    if (const char* env = std::getenv("JETSIM_MESH_PATH")) {
      std::stringstream ss(env);
      for (std::string d; std::getline(ss, d, ':');)
        if (!d.empty()) roots.emplace_back(d);
    }
    for (fs::path d = urdf_dir; !d.empty(); d = d.parent_path()) {
      roots.push_back(d);
      if (d == d.root_path()) break;
    }
    for (const fs::path& r : roots) {
      if (exists(r / rest)) return (r / rest).string();
      if (exists(r / rest_with_pkg)) return (r / rest_with_pkg).string();
    }
    return std::nullopt;
  }
  const fs::path p = fs::path(uri).is_absolute() ? fs::path(uri) : urdf_dir / uri;
  if (exists(p)) return p.string();
  return std::nullopt;
}

}  // namespace jetsim::render
