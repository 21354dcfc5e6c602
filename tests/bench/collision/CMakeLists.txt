# collision_bench: per-pose contact update on the Table 2.3 meshes (see common/domain/collision/README.md).
hvt_add_executable(collision_bench
  SOURCES collision_bench.cpp
  LIBS hvt::collision CLI11::CLI11 nlohmann_json::nlohmann_json)
