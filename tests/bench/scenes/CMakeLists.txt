# scenes_bench: Update() cost of every scene, the FEM back-substitution and the mass-spring
# step (see common/domain/scenes/README.md).
hvt_add_executable(scenes_bench
  SOURCES scenes_bench.cpp
  LIBS hvt::scenes CLI11::CLI11 nlohmann_json::nlohmann_json)
