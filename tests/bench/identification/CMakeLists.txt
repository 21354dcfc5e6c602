hvt_add_executable(identification_bench SOURCES identification_bench.cpp
  LIBS hvt::identification nlohmann_json::nlohmann_json)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(identification_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
# Reproduces the thesis-vs-ours tables of common/identification/README.md.
hvt_add_executable(identification_tables SOURCES identification_tables.cpp
  LIBS hvt::identification)
# Forward run of identified models on the real recordings (common/identification/test/
# testdata/real): forward mean |e| / identification mean |e| per recording, method and states.
hvt_add_executable(identification_forward_bench SOURCES forward_bench.cpp
  LIBS hvt::identification nlohmann_json::nlohmann_json)
target_compile_definitions(identification_forward_bench PRIVATE
  HVT_REAL_RECORDINGS_DIR="${PROJECT_SOURCE_DIR}/common/identification/test/testdata/real")
if(OpenMP_CXX_FOUND)
  target_link_libraries(identification_forward_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
