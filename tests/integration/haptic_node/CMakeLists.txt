if(NOT HVT_BUILD_TESTS)
  return()
endif()
add_executable(haptic_node_test haptic_node_test.cpp)
target_compile_options(haptic_node_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(haptic_node_test PRIVATE HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>"
  HVT_TESTDATA="${PROJECT_SOURCE_DIR}/tests/testdata"
  HVT_MODELS_DIR="${PROJECT_SOURCE_DIR}/common/protocols/training/models")
target_link_libraries(haptic_node_test PRIVATE hvt::proc nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(haptic_node_test haptic_node)
hvt_isolate(haptic_node_test)
gtest_discover_tests(haptic_node_test
  PROPERTIES LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION}
  DISCOVERY_TIMEOUT 60)
