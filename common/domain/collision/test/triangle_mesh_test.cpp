#include "hvt/collision/triangle_mesh.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "hvt/core/error.hpp"

namespace hvt::collision {
namespace {

std::string Data(const std::string& name) {
  return std::string(HVT_COLLISION_TESTDATA) + "/" + name;
}

/// The InputError message LoadMesh throws for `name`, or "" if it loads.
std::string LoadError(const std::string& name, const MeshLoadOptions& options = {}) {
  try {
    LoadMesh(Data(name), options);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

std::string Prefix(const std::string& name) { return "mesh file '" + Data(name) + "': "; }

void ExpectUnitCube(const TriangleMesh& mesh, double edge_m) {
  EXPECT_EQ(mesh.vertices_m.size(), 8u);  // identical vertices joined
  EXPECT_EQ(mesh.triangles.size(), 12u);
  const Eigen::AlignedBox3d box = mesh.Bounds();
  EXPECT_NEAR((box.min() - Eigen::Vector3d::Zero()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((box.max() - Eigen::Vector3d::Constant(edge_m)).norm(), 0.0, 1e-9);
  // Outward winding is kept from the file: the enclosed volume is positive.
  double vol6 = 0.0;
  for (const auto& t : mesh.triangles) {
    vol6 += mesh.vertices_m[t[0]].dot(mesh.vertices_m[t[1]].cross(mesh.vertices_m[t[2]]));
  }
  EXPECT_NEAR(vol6 / 6.0, edge_m * edge_m * edge_m, 1e-12);
}

TEST(LoadMesh, ReadsAsciiStlCube) { ExpectUnitCube(LoadMesh(Data("cube_ascii.stl")), 1.0); }

TEST(LoadMesh, ReadsBinaryStlCube) { ExpectUnitCube(LoadMesh(Data("cube_binary.stl")), 1.0); }

TEST(LoadMesh, ReadsPlyQuadsAsTriangles) {
  MeshLoadReport report;
  ExpectUnitCube(LoadMesh(Data("cube.ply"), {}, &report), 1.0);
  EXPECT_EQ(report.submeshes, 1u);
  EXPECT_EQ(report.dropped_degenerate, 0u);
}

TEST(LoadMesh, ReadsObjTetrahedron) {
  const TriangleMesh mesh = LoadMesh(Data("tetra.obj"));
  EXPECT_EQ(mesh.vertices_m.size(), 4u);
  EXPECT_EQ(mesh.triangles.size(), 4u);
  EXPECT_NEAR(mesh.Bounds().max().maxCoeff(), 1.0, 1e-12);
}

TEST(LoadMesh, ScalesMillimetresToMetres) {
  MeshLoadOptions mm;
  mm.unit_scale = 0.001;
  ExpectUnitCube(LoadMesh(Data("cube_mm.stl"), mm), 0.020);  // a 20 mm cube
}

TEST(LoadMesh, RejectsBadUnitScale) {
  for (double scale : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity()}) {
    MeshLoadOptions o;
    o.unit_scale = scale;
    EXPECT_NE(LoadError("cube_ascii.stl", o).find("unit_scale must be finite and > 0"),
              std::string::npos)
        << scale;
  }
}

TEST(LoadMesh, RejectsMissingFile) {
  EXPECT_EQ(LoadError("does_not_exist.stl"), Prefix("does_not_exist.stl") + "file not found");
}

TEST(LoadMesh, RejectsDirectory) {
  const std::string dir = std::string(HVT_COLLISION_TESTDATA);
  try {
    LoadMesh(dir);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "mesh file '" + dir + "': not a regular file");
  }
}

TEST(LoadMesh, RejectsEmptyFile) {
  EXPECT_EQ(LoadError("empty.stl"), Prefix("empty.stl") + "cannot be read: File is empty");
}

TEST(LoadMesh, RejectsGarbageWithAssimpError) {
  EXPECT_EQ(LoadError("garbage.stl"),
            Prefix("garbage.stl") +
                "cannot be read: Failed to determine STL storage representation for " +
                Data("garbage.stl") + ".");
}

TEST(LoadMesh, RejectsTruncatedBinaryStl) {
  EXPECT_EQ(LoadError("truncated_binary.stl"),
            Prefix("truncated_binary.stl") +
                "cannot be read: Failed to determine STL storage representation for " +
                Data("truncated_binary.stl") + ".");
}

TEST(LoadMesh, RejectsObjIndexOutOfRange) {
  EXPECT_EQ(LoadError("bad_index.obj"),
            Prefix("bad_index.obj") + "cannot be read: OBJ: vertex index out of range");
}

TEST(LoadMesh, RejectsFileWithoutTriangles) {
  EXPECT_EQ(LoadError("no_triangles.obj"), Prefix("no_triangles.obj") + "contains no triangles");
}

TEST(LoadMesh, RejectsTruncatedPly) {
  // assimp 5.2 accepts a PLY whose data ends early (and returns no faces); the header check
  // in LoadMesh names the problem first.
  EXPECT_EQ(LoadError("truncated.ply"),
            Prefix("truncated.ply") + "PLY data is shorter than its header says");
}

TEST(LoadMesh, RejectsMalformedPlyHeader) {
  // Found by the mesh fuzzer: assimp's PLY reader looped forever on a broken property line.
  const std::string path = testing::TempDir() + "broken_header.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x y\n"
                         "end_header\n0 0 0\n";
  std::string error;
  try {
    LoadMesh(path);
  } catch (const core::InputError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("malformed PLY header line 'property float x y'"), std::string::npos);
}

TEST(LoadMesh, RejectsNanVertexInStl) {
  EXPECT_EQ(
      LoadError("nan_vertex.stl"),
      Prefix("nan_vertex.stl") + "triangle 2 of mesh 0 has a non-finite vertex (nan, nan, nan)");
}

TEST(LoadMesh, RejectsNanVertexInObj) {
  EXPECT_EQ(LoadError("nan_vertex.obj"),
            Prefix("nan_vertex.obj") + "triangle 0 of mesh 0 has a non-finite vertex (nan, 1, 0)");
}

TEST(LoadMesh, RejectsDegenerateOnlyMesh) {
  EXPECT_EQ(LoadError("degenerate_only.stl"),
            Prefix("degenerate_only.stl") + "all 2 triangles are degenerate (zero area)");
}

TEST(LoadMesh, MalformedPlyFaceListIsLoadedOrRejectedNeverAborts) {
  // Found by the mesh fuzzer: a binary PLY whose face list runs past the data made assimp's
  // triangulation step fail an internal assertion and abort the process (vr_server --skull).
  try {
    const TriangleMesh m = LoadMesh(Data("bad_face_list.ply"));
    EXPECT_FALSE(m.triangles.empty());
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_face_list.ply"), std::string::npos);
  }
}

}  // namespace
}  // namespace hvt::collision
