#include "hvt/collision/generated_meshes.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "hvt/core/error.hpp"

namespace hvt::collision {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Mesh configs come from user configuration: report a bad value as an InputError.
void Require(bool ok, const char* what) {
  if (!ok) throw core::InputError(std::string("mesh generator config: ") + what);
}

/// Six times the signed volume enclosed by a closed mesh (> 0 for outward winding).
double SignedVolume6(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles) {
    v += mesh.vertices_m[t[0]].dot(mesh.vertices_m[t[1]].cross(mesh.vertices_m[t[2]]));
  }
  return v;
}

void FlipIfInward(TriangleMesh& mesh) {
  if (SignedVolume6(mesh) < 0.0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
}

/// Smooth relief on the unit sphere, |f| ≤ 1, zero at the poles (θ = 0, π) so that the
/// surface stays continuous there. θ from +y, φ around y.
double Relief(double theta, double phi) {
  const double s = std::sin(theta);
  return s * (0.45 * std::sin(3.0 * theta) * std::cos(2.0 * phi) +
              0.30 * std::cos(5.0 * theta) * std::sin(3.0 * phi + 0.7) +
              0.25 * std::sin(7.0 * theta + 0.3) * std::cos(5.0 * phi - 1.1));
}

}  // namespace

TriangleMesh MakeSkullMesh(const SkullMeshConfig& c) {
  Require(c.segments >= 3 && c.bands >= 2, "SkullMeshConfig needs segments >= 3 and bands >= 2");
  Require(c.strip_borders >= 0 && c.strip_borders <= c.bands - 1,
          "SkullMeshConfig.strip_borders must be in [0, bands - 1]");
  Require((c.size_m.array() > 0.0).all() && c.size_m.allFinite(),
          "SkullMeshConfig.size_m must be > 0");
  Require(std::abs(c.relief) < 0.5, "SkullMeshConfig.relief must be < 0.5");

  const int rings = c.bands - 1;        // interior latitude rings
  const int per_ring = c.segments + 1;  // + texture seam vertex (same position as the first)
  TriangleMesh mesh;
  mesh.vertices_m.reserve(2 + static_cast<std::size_t>(per_ring) * (rings + c.strip_borders));
  mesh.triangles.reserve(2 * static_cast<std::size_t>(c.segments) * rings);

  // Raw (unscaled) ring positions; copies at strip borders reuse the same numbers.
  std::vector<Eigen::Vector3d> ring_pos(static_cast<std::size_t>(per_ring));
  // upper[i]/lower[i]: first vertex index of ring i as used by the band above / below it.
  std::vector<int> upper(static_cast<std::size_t>(rings) + 2), lower(upper.size());

  mesh.vertices_m.emplace_back(0.0, 1.0, 0.0);  // north pole (θ = 0), index 0
  for (int i = 1; i <= rings; ++i) {
    const double theta = kPi * i / c.bands;
    for (int j = 0; j < c.segments; ++j) {
      const double phi = 2.0 * kPi * j / c.segments;
      const double r = 1.0 + c.relief * Relief(theta, phi);
      ring_pos[static_cast<std::size_t>(j)] =
          r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::cos(theta),
                              std::sin(theta) * std::sin(phi));
    }
    ring_pos[static_cast<std::size_t>(c.segments)] = ring_pos[0];  // seam: identical position
    // Ring i is a strip border when floor(i·B/R) steps: exactly B of the R rings, spread evenly.
    const bool border = (i * c.strip_borders) / rings != ((i - 1) * c.strip_borders) / rings;
    const int copies = border ? 2 : 1;
    for (int k = 0; k < copies; ++k) {
      if (k == 0) upper[static_cast<std::size_t>(i)] = static_cast<int>(mesh.vertices_m.size());
      lower[static_cast<std::size_t>(i)] = static_cast<int>(mesh.vertices_m.size());
      for (const auto& p : ring_pos) mesh.vertices_m.push_back(p);
    }
  }
  const int south = static_cast<int>(mesh.vertices_m.size());
  mesh.vertices_m.emplace_back(0.0, -1.0, 0.0);

  // Quad between ring a (above) and ring b (below): (a_j, b_j, b_j+1), (a_j, b_j+1, a_j+1);
  // the polar fans are the same pattern with one side collapsed, so the winding is consistent.
  for (int j = 0; j < c.segments; ++j) {
    const int b = upper[1];
    mesh.triangles.emplace_back(0, b + j, b + j + 1);
  }
  for (int i = 1; i < rings; ++i) {
    const int a = lower[static_cast<std::size_t>(i)];
    const int b = upper[static_cast<std::size_t>(i) + 1];
    for (int j = 0; j < c.segments; ++j) {
      mesh.triangles.emplace_back(a + j, b + j, b + j + 1);
      mesh.triangles.emplace_back(a + j, b + j + 1, a + j + 1);
    }
  }
  for (int j = 0; j < c.segments; ++j) {
    const int a = lower[static_cast<std::size_t>(rings)];
    mesh.triangles.emplace_back(a + j, south, a + j + 1);
  }

  // Scale each axis so that the bounding box is exactly size_m, centred on the origin.
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const Eigen::Vector3d centre = box.center();
  const Eigen::Vector3d scale = c.size_m.cwiseQuotient(box.sizes());
  for (auto& v : mesh.vertices_m) v = (v - centre).cwiseProduct(scale);
  FlipIfInward(mesh);
  return mesh;
}

TriangleMesh MakeDrillMesh(const DrillMeshConfig& c) {
  Require(c.bit_segments >= 3 && c.bit_rings >= 2 && c.handle_segments >= 1,
          "DrillMeshConfig needs bit_segments >= 3, bit_rings >= 2, handle_segments >= 1");
  Require(c.size_m.allFinite() && (c.size_m.array() > 0.0).all(),
          "DrillMeshConfig.size_m must be > 0");
  Require(c.bit_exposed_m > 0.0 && c.bit_exposed_m < c.size_m.z(),
          "DrillMeshConfig.bit_exposed_m must be in (0, size_m.z)");
  Require(c.bit_radius_m > 0.0 && 2.0 * c.bit_radius_m < c.size_m.head<2>().minCoeff(),
          "DrillMeshConfig.bit_radius_m: the bit must be thinner than the handle");
  Require(c.point_angle_rad > 0.0 && c.point_angle_rad < kPi,
          "DrillMeshConfig.point_angle_rad must be in (0, pi)");
  const double cone_h = c.bit_radius_m / std::tan(0.5 * c.point_angle_rad);
  const double z_back = -(c.bit_exposed_m + c.bit_inset_m);
  Require(cone_h < c.bit_exposed_m && z_back > -c.size_m.z(),
          "DrillMeshConfig: the bit (exposed + inset + point) does not fit in size_m.z");

  TriangleMesh mesh;
  // Bit: rings from the back cap (k = 0) to the base of the point (k = bit_rings − 1), each
  // with a texture seam vertex; then the back-cap centre and the apex (the tip).
  const int per_ring = c.bit_segments + 1;
  for (int k = 0; k < c.bit_rings; ++k) {
    const double z = z_back + (-cone_h - z_back) * k / (c.bit_rings - 1);
    for (int j = 0; j < c.bit_segments; ++j) {
      const double phi = 2.0 * kPi * j / c.bit_segments;
      mesh.vertices_m.emplace_back(c.bit_radius_m * std::cos(phi), c.bit_radius_m * std::sin(phi),
                                   z);
    }
    mesh.vertices_m.push_back(mesh.vertices_m[static_cast<std::size_t>(k * per_ring)]);  // seam
  }
  const int back_centre = static_cast<int>(mesh.vertices_m.size());
  mesh.vertices_m.emplace_back(0.0, 0.0, z_back);
  const int apex = static_cast<int>(mesh.vertices_m.size());
  mesh.vertices_m.emplace_back(0.0, 0.0, 0.0);  // the tip: origin of T

  // Outward winding for a ring sequence along +z: (a_j, a_j+1, b_j+1), (a_j, b_j+1, b_j).
  for (int j = 0; j < c.bit_segments; ++j) {
    mesh.triangles.emplace_back(back_centre, j + 1, j);
  }
  for (int k = 0; k + 1 < c.bit_rings; ++k) {
    const int a = k * per_ring, b = (k + 1) * per_ring;
    for (int j = 0; j < c.bit_segments; ++j) {
      mesh.triangles.emplace_back(a + j, a + j + 1, b + j + 1);
      mesh.triangles.emplace_back(a + j, b + j + 1, b + j);
    }
  }
  for (int j = 0; j < c.bit_segments; ++j) {
    const int a = (c.bit_rings - 1) * per_ring;
    mesh.triangles.emplace_back(a + j, a + j + 1, apex);
  }

  // Handle: a box prism from z = −size.z to z = −bit_exposed, corners counter-clockwise seen
  // from +z.
  const double hx = 0.5 * c.size_m.x(), hy = 0.5 * c.size_m.y();
  const Eigen::Vector2d corner[4] = {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}};
  const int h0 = static_cast<int>(mesh.vertices_m.size());
  for (int k = 0; k <= c.handle_segments; ++k) {
    const double z = -c.size_m.z() + (c.size_m.z() - c.bit_exposed_m) * k / c.handle_segments;
    for (const auto& xy : corner) mesh.vertices_m.emplace_back(xy.x(), xy.y(), z);
  }
  for (int k = 0; k < c.handle_segments; ++k) {
    const int a = h0 + 4 * k, b = h0 + 4 * (k + 1);
    for (int j = 0; j < 4; ++j) {
      const int jn = (j + 1) % 4;
      mesh.triangles.emplace_back(a + j, a + jn, b + jn);
      mesh.triangles.emplace_back(a + j, b + jn, b + j);
    }
  }
  const int top = h0 + 4 * c.handle_segments;
  mesh.triangles.emplace_back(h0 + 0, h0 + 2, h0 + 1);  // back face, normal −z
  mesh.triangles.emplace_back(h0 + 0, h0 + 3, h0 + 2);
  mesh.triangles.emplace_back(top + 0, top + 1, top + 2);  // front face, normal +z
  mesh.triangles.emplace_back(top + 0, top + 2, top + 3);
  return mesh;
}

}  // namespace hvt::collision
