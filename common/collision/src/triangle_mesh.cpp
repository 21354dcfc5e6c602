#include "hvt/collision/triangle_mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>

#include "hvt/core/error.hpp"

namespace hvt::collision {

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& v : vertices_m) box.extend(v);
  return box;
}

namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw core::InputError("mesh file '" + path + "': " + problem);
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path, const MeshLoadOptions& options,
                      MeshLoadReport* report) {
  if (!(std::isfinite(options.unit_scale) && options.unit_scale > 0.0)) {
    std::ostringstream os;
    os << "unit_scale must be finite and > 0 (1 for metres, 0.001 for millimetres), got "
       << options.unit_scale;
    Fail(path, os.str());
  }
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) Fail(path, "file not found");
  if (!std::filesystem::is_regular_file(status)) Fail(path, "not a regular file");

  Assimp::Importer importer;
  // Keep only what we need: no normals, UVs, colours, materials, cameras, lights.
  importer.SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS);
  // No aiProcess_FindInvalidData / FindDegenerates: they would silently repair what we want to
  // report (NaN vertices) or count ourselves (degenerate triangles). No aiProcess_Triangulate:
  // on some malformed files (a binary PLY with a bad face list, found by the mesh fuzzer) its
  // internal assertion aborts the process; polygons are split into fans below instead.
  const unsigned flags = aiProcess_RemoveComponent | aiProcess_JoinIdenticalVertices |
                         aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (scene == nullptr) {
    std::string err = importer.GetErrorString();
    if (err.empty()) err = "unknown error";
    Fail(path, "cannot be read: " + err);
  }

  TriangleMesh mesh;
  MeshLoadReport rep;
  rep.submeshes = scene->mNumMeshes;
  std::size_t total_triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices_m.size());
    // Copy the vertices; only those used by a triangle are checked for finiteness below, so a
    // stray unused NaN does not reject a file (assimp keeps unused vertices of point meshes).
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D& v = am->mVertices[i];
      mesh.vertices_m.emplace_back(options.unit_scale * static_cast<double>(v.x),
                                   options.unit_scale * static_cast<double>(v.y),
                                   options.unit_scale * static_cast<double>(v.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices < 3 || face.mIndices == nullptr) {
        ++rep.ignored_non_triangles;  // points and lines
        continue;
      }
      // A polygon becomes a fan around its first vertex (exact for convex faces, e.g. quads).
      for (unsigned k = 2; k < face.mNumIndices; ++k) {
        ++total_triangles;
        const unsigned idx[3] = {face.mIndices[0], face.mIndices[k - 1], face.mIndices[k]};
        Eigen::Vector3i tri;
        for (int c = 0; c < 3; ++c) {
          if (idx[c] >= am->mNumVertices) {
            Fail(path, "face " + std::to_string(f) + " of mesh " + std::to_string(m) +
                           " has a vertex index out of range");
          }
          tri[c] = base + static_cast<int>(idx[c]);
          const Eigen::Vector3d& v = mesh.vertices_m[static_cast<std::size_t>(tri[c])];
          if (!v.allFinite()) {
            std::ostringstream os;
            os << "triangle " << f << " of mesh " << m << " has a non-finite vertex (" << v.x()
               << ", " << v.y() << ", " << v.z() << ")";
            Fail(path, os.str());
          }
        }
        const Eigen::Vector3d& a = mesh.vertices_m[static_cast<std::size_t>(tri[0])];
        const Eigen::Vector3d& b = mesh.vertices_m[static_cast<std::size_t>(tri[1])];
        const Eigen::Vector3d& c = mesh.vertices_m[static_cast<std::size_t>(tri[2])];
        const Eigen::Vector3d n = (b - a).cross(c - a);
        // Zero area, relative to the edge lengths (scale-free).
        const double scale2 =
            std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
        if (!(n.squaredNorm() > 1e-24 * scale2 * scale2)) {
          ++rep.dropped_degenerate;
          continue;
        }
        mesh.triangles.push_back(tri);
      }
    }
  }
  if (total_triangles == 0) Fail(path, "contains no triangles");
  if (mesh.triangles.empty()) {
    Fail(path, "all " + std::to_string(total_triangles) + " triangles are degenerate (zero area)");
  }
  // Keep only the vertices some triangle uses (FCL bounds every vertex, so an unused NaN would
  // poison the object's bounding box), in first-use order.
  std::vector<int> remap(mesh.vertices_m.size(), -1);
  std::vector<Eigen::Vector3d> used;
  used.reserve(mesh.vertices_m.size());
  for (auto& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(tri[k])];
      if (r < 0) {
        r = static_cast<int>(used.size());
        used.push_back(mesh.vertices_m[static_cast<std::size_t>(tri[k])]);
      }
      tri[k] = r;
    }
  }
  mesh.vertices_m = std::move(used);
  if (report != nullptr) *report = rep;
  return mesh;
}

}  // namespace hvt::collision
