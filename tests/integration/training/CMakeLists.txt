if(NOT HVT_BUILD_TESTS OR NOT TARGET vr_server OR NOT TARGET trainer_console)
  return()
endif()
add_executable(training_process_test training_process_test.cpp)
target_compile_options(training_process_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(training_process_test PRIVATE
  HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>" HVT_VR_SERVER="$<TARGET_FILE:vr_server>"
  HVT_CONSOLE="$<TARGET_FILE:trainer_console>" HVT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HVT_TESTDATA="${PROJECT_SOURCE_DIR}/tests/testdata")
target_link_libraries(training_process_test PRIVATE hvt::proc hvt::training
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(training_process_test haptic_node vr_server trainer_console)
hvt_isolate(training_process_test)
gtest_discover_tests(training_process_test
  PROPERTIES LABELS integration TIMEOUT 180 ${HVT_DDS_ISOLATION} ${HVT_SESSION_TEST} DISCOVERY_TIMEOUT 60)
