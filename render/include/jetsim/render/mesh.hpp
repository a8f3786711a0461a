// Triangle meshes for URDF mesh visuals: STL (binary and ASCII) and Wavefront OBJ readers, and the
// resolution of URDF mesh URIs (relative paths, file://, package://) to files.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "jetsim/common/spatial.hpp"

namespace jetsim::render {

/// Unindexed triangles: 9 floats per triangle in `positions` and `normals` (one normal per vertex).
struct TriangleMesh {
  std::vector<float> positions;
  std::vector<float> normals;
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< bounding box in the mesh frame

  std::size_t triangles() const { return positions.size() / 9; }
};

/// Reads an STL file (binary or ASCII). Throws InputError (with the path) on unreadable or malformed files.
TriangleMesh loadStl(const std::string& path);
/// Reads a Wavefront OBJ file: v, vn and f records (polygons are fanned into triangles; v, v/t, v//n and
/// v/t/n forms; negative indices). Faces without normals get flat normals. Throws InputError.
TriangleMesh loadObj(const std::string& path);
/// Chooses the reader by extension (.stl, .obj, case-insensitive). Throws InputError for other formats.
TriangleMesh loadMesh(const std::string& path);

/// The file a URDF mesh URI names, or nullopt when none exists. `urdf_path` is the URDF file the URI is
/// relative to. package://PKG/REST is looked up as REST and PKG/REST under the URDF's directory and each
/// of its ancestors, and under each directory of the JETSIM_MESH_PATH environment variable (':'-separated).
std::optional<std::string> resolveMeshUri(const std::string& uri, const std::string& urdf_path);

}  // namespace jetsim::render
