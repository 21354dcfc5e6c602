# DDS Security: secure pairs per vendor, an unauthenticated participant shut out, mixed vendors
# pinned, bad --secure folders refused. Keys are generated per run in a temp folder.
hvt_add_executable(secure_probe SOURCES secure_probe.cpp LIBS hvt::transport hvt::cli)
if(NOT HVT_BUILD_TESTS)
  return()
endif()
add_executable(security_test security_test.cpp)
target_compile_options(security_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(security_test PRIVATE
  HVT_SECURE_PROBE="$<TARGET_FILE:secure_probe>"
  HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>"
  HVT_SECURITY_SETUP="${PROJECT_SOURCE_DIR}/launch-scripts/security-setup"
  HVT_HAVE_FASTDDS_TESTS=$<BOOL:${HVT_WITH_FASTDDS}>
  HVT_HAVE_CYCLONEDDS_TESTS=$<BOOL:${HVT_WITH_CYCLONEDDS}>)
target_link_libraries(security_test PRIVATE hvt::proc nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main)
add_dependencies(security_test secure_probe haptic_node)
hvt_isolate(security_test)
gtest_discover_tests(security_test
  PROPERTIES LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION}
  DISCOVERY_TIMEOUT 60)
# latency_bench --secure writes security.<vendor>.oneway_us.{p50,p99} (keys made per run).
if(TARGET latency_bench)
  foreach(vendor fastdds cyclonedds)
    if(vendor STREQUAL "fastdds" AND NOT HVT_WITH_FASTDDS)
      continue()
    endif()
    if(vendor STREQUAL "cyclonedds" AND NOT HVT_WITH_CYCLONEDDS)
      continue()
    endif()
    add_test(NAME integration.latency_bench.secure_${vendor}
      COMMAND ${HVT_NETNS_EXEC} ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:latency_bench> -DVENDOR=${vendor}
              -DSETUP=${PROJECT_SOURCE_DIR}/launch-scripts/security-setup
              -DKEYS=${CMAKE_CURRENT_BINARY_DIR}/bench_keys_${vendor}
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/secure_${vendor}.json
              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench_keys.cmake)
    set_tests_properties(integration.latency_bench.secure_${vendor} PROPERTIES
      LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION}
      SKIP_REGULAR_EXPRESSION "SKIPPED: openssl")
  endforeach()
endif()
