# hvt_collision: meshes (assimp), FCL bounding-volume hierarchies, per-user contact queries.
# FCL and assimp stay behind the implementation files (PRIVATE); the public headers need only
# hvt::core and Eigen.
find_package(fcl REQUIRED)
find_package(assimp REQUIRED)

hvt_add_library(collision SOURCES
  src/triangle_mesh.cpp
  src/generated_meshes.cpp
  src/collision_world.cpp
  src/contact_query.cpp)
target_link_libraries(hvt_collision
  PUBLIC hvt::core Eigen3::Eigen
  PRIVATE fcl assimp::assimp)

hvt_add_test(collision_test
  SOURCES
    test/triangle_mesh_test.cpp
    test/generated_meshes_test.cpp
    test/contact_query_test.cpp
  LIBS hvt::collision
  LABELS unit)

# Own executable: it replaces the global operator new to count allocations.
hvt_add_test(collision_alloc_test
  SOURCES test/contact_query_alloc_test.cpp
  LIBS hvt::collision fcl
  LABELS unit)
if(TARGET collision_test)
  target_compile_definitions(collision_test PRIVATE
    HVT_COLLISION_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/test/testdata")
endif()
