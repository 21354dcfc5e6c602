#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_entries.hpp"
#include "hvt/collision/collision_world.hpp"
#include "hvt/collision/generated_meshes.hpp"
#include "hvt/collision/triangle_mesh.hpp"
#include "hvt/core/error.hpp"

namespace hvt::fuzz {
namespace {

// One file per process and extension, rewritten for every input (LoadMesh reads files only).
std::string TempPath(const char* ext) {
  return (std::filesystem::temp_directory_path() /
          ("hvt_mesh_fuzz_" + std::to_string(::getpid()) + ext))
      .string();
}

}  // namespace

int FuzzMeshFile(const uint8_t* data, std::size_t size) {
  if (size == 0) return 1;
  // 's' / 'o' / 'p' (the seed corpus) or any other byte modulo 3.
  static const char* const kExtensions[] = {".stl", ".obj", ".ply"};
  const char* ext = data[0] == 's'   ? kExtensions[0]
                    : data[0] == 'o' ? kExtensions[1]
                    : data[0] == 'p' ? kExtensions[2]
                                     : kExtensions[data[0] % 3];
  const std::string path = TempPath(ext);
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    HVT_DEMAND(static_cast<bool>(f), "cannot write the temporary mesh file " + path);
  }
  collision::TriangleMesh mesh;
  collision::MeshLoadReport report;
  try {
    mesh = collision::LoadMesh(path, {}, &report);
  } catch (const core::InputError&) {
    std::filesystem::remove(path);
    return 1;
  }
  std::filesystem::remove(path);
  HVT_DEMAND(!mesh.triangles.empty(), "mesh without triangles accepted");
  const int n = static_cast<int>(mesh.vertices_m.size());
  for (const auto& v : mesh.vertices_m) HVT_DEMAND(v.allFinite(), "non-finite vertex accepted");
  for (const auto& t : mesh.triangles) {
    HVT_DEMAND(t.minCoeff() >= 0 && t.maxCoeff() < n, "triangle index out of range accepted");
  }
  // Everything LoadMesh accepts must build a collision world (vr_server --skull FILE).
  collision::SceneObject object;
  object.id = 1;
  object.name = "fuzz";
  object.mesh = std::move(mesh);
  collision::ToolModel tool;
  // A one-triangle tool: the BVH of the object under test is what matters, and the drill's
  // would dominate the time per input.
  tool.mesh.vertices_m = {{0.0, 0.0, 0.0}, {0.001, 0.0, 0.0}, {0.0, 0.001, 0.0}};
  tool.mesh.triangles = {{0, 1, 2}};
  std::vector<collision::SceneObject> objects;
  objects.push_back(std::move(object));
  try {
    (void)collision::CollisionWorld::Create(std::move(objects), std::move(tool));
  } catch (const core::InputError&) {
    HVT_DEMAND(false, "a mesh LoadMesh accepted was refused by CollisionWorld::Create");
  }
  return 0;
}

}  // namespace hvt::fuzz
