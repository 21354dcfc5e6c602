#pragma once
/// Generated default meshes with the triangle counts and sizes of the thesis' skull and drill
/// (thesis §2.4, Table 2.3). Deterministic: the same config gives bit-identical meshes.

#include "hvt/collision/triangle_mesh.hpp"

namespace hvt::collision {

/// A closed, star-shaped "skull": a latitude–longitude ellipsoid with a smooth surface relief,
/// scaled per axis so that its bounding box is exactly `size_m`, centred on the origin of its
/// object frame O. The polar axis is y (front–back), so the poles are not on the top (+z) or
/// the sides (±x) where drilling happens.
///
/// Like a mesh exported from a CT segmentation it is cut into latitude strips and has a
/// texture seam: the vertices on strip borders and on the seam are duplicated at *identical*
/// positions, so the surface is geometrically closed (no gaps) but the vertex count matches
/// Table 2.3. Defaults: 277 segments × 89 bands = 48 752 triangles (Table 2.3: 48 752),
/// 58 strip borders → 40 590 vertices (Table 2.3: 40 561, +0.07 %).
struct SkullMeshConfig {
  Eigen::Vector3d size_m{0.1921, 0.2420, 0.3225};  ///< bounding box x × y × z [m]
  int segments = 277;                              ///< around the polar (y) axis
  int bands = 89;          ///< pole to pole (2 polar fans + bands − 2 quad bands)
  int strip_borders = 58;  ///< latitude rings whose vertices are duplicated (≤ bands − 1)
  double relief = 0.02;    ///< relief amplitude relative to the radius (0 = ellipsoid)
};

/// Triangles of MakeSkullMesh(config): 2 · segments · (bands − 1).
/// Vertices: 2 + (segments + 1) · (bands − 1 + strip_borders).
/// @throws core::InputError naming the field for segments < 3, bands < 2, strip_borders outside
///   [0, bands − 1], a non-positive size or |relief| ≥ 0.5.
TriangleMesh MakeSkullMesh(const SkullMeshConfig& config = {});

/// A surgical drill in the tool frame T: origin at the drill tip, +z_T along the bit from the
/// handle towards the tip (the feed / drilling direction), x_T across the handle's wide side.
/// A handle box (x × y = size_m.x × size_m.y, from z = −size_m.z to z = −bit_exposed_m) and a
/// cylindrical bit of `bit_radius_m` with a 118° conical point whose apex is the tip (0, 0, 0).
/// The bit starts `bit_inset_m` inside the handle. Both parts are closed; the bit has a
/// texture seam (one duplicated vertex per ring).
/// Defaults: 78 segments × 27 rings and a handle split into 9 segments along z give 4 288 triangles
/// and 2 175 vertices (Table 2.3: 4 288 / 2 175), bounding box 5.74 × 2.68 × 25.04 cm.
struct DrillMeshConfig {
  Eigen::Vector3d size_m{0.0574, 0.0268, 0.2504};  ///< bounding box x × y × z [m]
  double bit_exposed_m = 0.12;                     ///< from the handle's front face to the tip [m]
  double bit_inset_m = 0.005;                      ///< bit length hidden inside the handle [m]
  double bit_radius_m = 0.0015;                    ///< 3 mm bit
  double point_angle_rad = 2.059488517353309;      ///< 118° drill point
  int bit_segments = 78;                           ///< around the bit
  int bit_rings = 27;       ///< rings along the bit (back cap … base of the point)
  int handle_segments = 9;  ///< handle sides split into this many segments along z
};

/// Triangles of MakeDrillMesh(config): 2 · bit_segments · bit_rings + 8 · handle_segments + 4.
/// Vertices: (bit_segments + 1) · bit_rings + 2 + 4 · (handle_segments + 1).
/// @throws core::InputError naming the field when a count is too small, a size is not > 0,
///   the bit is not thinner than the handle or does not fit its length.
TriangleMesh MakeDrillMesh(const DrillMeshConfig& config = {});

}  // namespace hvt::collision
