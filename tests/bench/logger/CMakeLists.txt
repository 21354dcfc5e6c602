# logger_bench: eval_logger's insert throughput, loss, CPU and TrialResult latency (README,
# "Evaluation logger"). Drives the real eval_logger and eval_feed processes.
if(NOT TARGET eval_logger OR NOT TARGET eval_feed)
  return()
endif()
hvt_add_executable(logger_bench SOURCES logger_bench.cpp
  LIBS hvt_eval_logger_app hvt::proc hvt::cli PkgConfig::SQLITE3 nlohmann_json::nlohmann_json)
target_compile_definitions(logger_bench PRIVATE HVT_EVAL_LOGGER="$<TARGET_FILE:eval_logger>"
  HVT_EVAL_FEED="$<TARGET_FILE:eval_feed>")
add_dependencies(logger_bench eval_logger eval_feed)
if(HVT_BUILD_TESTS)
  # Smoke run: every key is written (a benchmark never asserts on its figures).
  add_test(NAME logger_bench_smoke
    COMMAND ${HVT_NETNS_EXEC} ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:logger_bench>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/logger_bench_smoke.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_keys.cmake)
  set_tests_properties(logger_bench_smoke PROPERTIES LABELS "bench;smoke" TIMEOUT 300
    ${HVT_DDS_ISOLATION})
endif()
