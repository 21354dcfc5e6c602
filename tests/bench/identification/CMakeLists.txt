hvt_add_executable(identification_bench SOURCES identification_bench.cpp
  LIBS hvt::identification nlohmann_json::nlohmann_json)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(identification_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
# Reproduces the thesis-vs-ours tables of common/domain/identification/README.md.
hvt_add_executable(identification_tables SOURCES identification_tables.cpp
  LIBS hvt::identification)
# Forward run of identified models on the real recordings (common/domain/identification/test/
# testdata/real): forward mean |e| / identification mean |e| per recording, method and states.
hvt_add_executable(identification_forward_bench SOURCES forward_bench.cpp
  LIBS hvt::identification nlohmann_json::nlohmann_json)
target_compile_definitions(identification_forward_bench PRIVATE
  HVT_REAL_RECORDINGS_DIR="${PROJECT_SOURCE_DIR}/common/domain/identification/test/testdata/real")
if(OpenMP_CXX_FOUND)
  target_link_libraries(identification_forward_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
if(HVT_BUILD_TESTS)
  # Smoke run (≈ 2 s): every recording × method × states cell is written (a benchmark never
  # asserts on its figures).
  add_test(NAME identification_forward_bench_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:identification_forward_bench>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/identification_forward_bench_smoke.json
      -DDATA=${PROJECT_SOURCE_DIR}/common/domain/identification/test/testdata/real
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_forward_keys.cmake)
  set_tests_properties(identification_forward_bench_smoke PROPERTIES LABELS "bench;smoke"
    TIMEOUT 120)
endif()
