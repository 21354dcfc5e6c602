# training_bench: cost of every training strategy and of the trainer model device, and the
# thesis §4.3.3 FVL feed-forward vs pause/play simulation (common/protocols/training/README.md).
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
  # README's §4.3.3 table = table_from_json.py on the bench's JSON (deterministic figures).
  find_program(HVT_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT HVT_SYSTEM_PYTHON)
    set(HVT_SYSTEM_PYTHON python3)
  endif()
  add_test(NAME training_bench_readme_table
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:training_bench>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/training_bench_table.json
      -DPYTHON=${HVT_SYSTEM_PYTHON} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/table_from_json.py
      -DREADME=${PROJECT_SOURCE_DIR}/common/protocols/training/README.md
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_table.cmake)
  set_tests_properties(training_bench_readme_table PROPERTIES LABELS "unit;bench" TIMEOUT 60)
endif()
