# training_bench: cost of every training strategy and of the trainer model device, and the
# thesis §4.3.3 FVL feed-forward vs pause/play simulation (common/training/README.md).
hvt_add_executable(training_bench
  SOURCES training_bench.cpp
  LIBS hvt::training hvt::scenes hvt::rt hvt::alloc_counter hvt::plot CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(HVT_BUILD_TESTS)
  # Smoke run: every key is written (a benchmark never asserts on its figures).
  add_test(NAME training_bench_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:training_bench>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/training_bench_smoke.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_keys.cmake)
  set_tests_properties(training_bench_smoke PROPERTIES LABELS "bench;smoke" TIMEOUT 300)
endif()
