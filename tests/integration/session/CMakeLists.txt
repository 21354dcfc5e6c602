if(NOT HVT_BUILD_TESTS OR NOT TARGET session OR NOT TARGET eval_logger OR NOT TARGET skillid)
  return()
endif()
add_executable(session_process_test session_process_test.cpp)
target_compile_options(session_process_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(session_process_test PRIVATE
  HVT_BUILD_DIR="${CMAKE_BINARY_DIR}" HVT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(session_process_test PRIVATE hvt::proc nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
add_dependencies(session_process_test haptic_node vr_server trainer_console session eval_logger
  skillid fault_bench)
hvt_isolate(session_process_test)
gtest_discover_tests(session_process_test
  PROPERTIES LABELS integration TIMEOUT 240 ${HVT_DDS_ISOLATION} ${HVT_SESSION_TEST} DISCOVERY_TIMEOUT 60)
