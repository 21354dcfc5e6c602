#include "hvt/collision/triangle_mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// Bytes of a PLY scalar type, 0 for an unknown name.
std::size_t PlyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" ||
      t == "float32") {
    return 4;
  }
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// assimp 5.2's PLY reader loops forever on some malformed headers and reads past short data
// (found by the mesh fuzzer), so a PLY header is checked here first: known line kinds and
// types only, and element counts that the rest of the file can hold.
void CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;  // not PLY: assimp decides
  bool binary = false;
  std::size_t min_bytes = 0;  // binary: smallest data size the header implies
  std::size_t values = 0;     // ascii: number of values the header implies
  std::size_t element_count = 0;
  bool ended = false;
  for (int n = 0; n < 10000 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header" && tok.size() == 1) {
      ended = true;
      break;
    }
    if (tok[0] == "format" && tok.size() == 3) {
      binary = tok[1] != "ascii";
      if (tok[1] != "ascii" && tok[1] != "binary_little_endian" && tok[1] != "binary_big_endian") {
        Fail(path, "malformed PLY header: unknown format '" + tok[1] + "'");
      }
      continue;
    }
    if (tok[0] == "element" && tok.size() == 3 &&
        tok[2].find_first_not_of("0123456789") == std::string::npos && tok[2].size() <= 9) {
      element_count = std::stoul(tok[2]);
      continue;
    }
    if (tok[0] == "property" && tok.size() == 3 && PlyTypeSize(tok[1]) > 0) {
      min_bytes += element_count * PlyTypeSize(tok[1]);
      values += element_count;
      continue;
    }
    if (tok[0] == "property" && tok.size() == 5 && tok[1] == "list" && PlyTypeSize(tok[2]) > 0 &&
        PlyTypeSize(tok[3]) > 0) {
      min_bytes += element_count * PlyTypeSize(tok[2]);
      values += element_count;
      continue;
    }
    Fail(path, "malformed PLY header line '" + line.substr(0, 60) + "'");
  }
  if (!ended) Fail(path, "malformed PLY header: no end_header");
  const auto here = in.tellg();
  in.seekg(0, std::ios::end);
  const auto rest = static_cast<std::size_t>(in.tellg() - here);
  if ((binary && min_bytes > rest) || (!binary && values > rest)) {
    Fail(path, "PLY data is shorter than its header says");
  }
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

  CheckPlyHeader(path);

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
