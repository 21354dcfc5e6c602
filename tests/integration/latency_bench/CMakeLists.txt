# Smoke run of the benchmark: one short pair, checks that every documented key is written.
if(NOT HVT_BUILD_TESTS OR NOT HVT_WITH_CYCLONEDDS)
  return()
endif()
add_test(NAME integration.latency_bench.smoke
  COMMAND ${HVT_NETNS_EXEC} ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:latency_bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_keys.cmake)
set_tests_properties(integration.latency_bench.smoke PROPERTIES
  LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION})
