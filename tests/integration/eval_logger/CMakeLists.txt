# eval_feed: a test publisher for eval_logger (also driven by tests/bench/logger).
if(NOT TARGET eval_logger)
  return()
endif()
hvt_add_executable(eval_feed SOURCES eval_feed.cpp
  LIBS hvt::transport hvt::cli nlohmann_json::nlohmann_json)
if(NOT HVT_BUILD_TESTS)
  return()
endif()
# eval_logger and eval_feed as processes across the vendor matrix, kill -9, bad databases.
add_executable(eval_logger_process_test eval_logger_process_test.cpp)
target_compile_options(eval_logger_process_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(eval_logger_process_test PRIVATE
  HVT_EVAL_LOGGER="$<TARGET_FILE:eval_logger>" HVT_EVAL_FEED="$<TARGET_FILE:eval_feed>")
target_link_libraries(eval_logger_process_test PRIVATE hvt::proc hvt::transport
  PkgConfig::SQLITE3 nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(eval_logger_process_test eval_logger eval_feed)
if(TARGET haptic_node AND TARGET vr_server)
  target_compile_definitions(eval_logger_process_test PRIVATE
    HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>" HVT_VR_SERVER="$<TARGET_FILE:vr_server>")
  add_dependencies(eval_logger_process_test haptic_node vr_server)
endif()
hvt_isolate(eval_logger_process_test)
gtest_discover_tests(eval_logger_process_test
  PROPERTIES LABELS integration TIMEOUT 180 ${HVT_DDS_ISOLATION} ${HVT_SESSION_TEST} DISCOVERY_TIMEOUT 60)
