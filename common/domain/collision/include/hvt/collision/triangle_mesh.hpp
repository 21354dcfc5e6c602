#pragma once
/// Triangle meshes: the plain data the collision world is built from, and loading them from
/// STL, OBJ or PLY files (through assimp; assimp never appears in this header).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace hvt::collision {

/// An indexed triangle mesh in its own frame (object frame O or tool frame T), metres.
/// Triangles are counter-clockwise seen from outside, so (v1 − v0) × (v2 − v0) points out
/// (the generated meshes guarantee this; loaded meshes keep the file's winding, and the
/// contact query does not rely on it).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;  ///< vertex positions [m]
  std::vector<Eigen::Vector3i> triangles;   ///< vertex indices, 0-based

  /// Axis-aligned bounds of the vertices (empty box for an empty mesh).
  Eigen::AlignedBox3d Bounds() const;
};

/// Options for LoadMesh.
struct MeshLoadOptions {
  /// File units → metres: 1.0 for files in metres, 0.001 for millimetres (most STL files
  /// from CAD or CT segmentation), 0.01 for centimetres. Must be finite and > 0.
  double unit_scale = 1.0;
};

/// What LoadMesh found besides the mesh.
struct MeshLoadReport {
  std::size_t submeshes = 0;              ///< assimp meshes merged into one
  std::size_t dropped_degenerate = 0;     ///< zero-area triangles removed
  std::size_t ignored_non_triangles = 0;  ///< point and line primitives skipped
};

/// Loads an STL (ASCII or binary), OBJ or PLY file with assimp, merges every mesh of the file
/// (node transforms applied), joins identical vertices, splits polygons into triangle fans
/// around their first vertex (exact for convex faces), scales by `options.unit_scale` and
/// drops zero-area triangles. Not real-time: allocates and reads the file.
///
/// @throws core::InputError naming the file and the problem when
///   - the file does not exist or is not a regular file,
///   - `options.unit_scale` is not finite and > 0,
///   - assimp cannot read it (empty, garbage, malformed: assimp's error string is included),
///   - it contains no triangles,
///   - a vertex used by a triangle is not finite (NaN or inf),
///   - every triangle is degenerate (zero area).
TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& options = {},
                      MeshLoadReport* report = nullptr);

}  // namespace hvt::collision
