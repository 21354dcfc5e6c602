if(NOT HVT_BUILD_TESTS OR NOT TARGET vr_server)
  return()
endif()
add_executable(drilling_e2e_test drilling_e2e_test.cpp)
target_compile_options(drilling_e2e_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(drilling_e2e_test PRIVATE
  HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>" HVT_VR_SERVER="$<TARGET_FILE:vr_server>")
target_link_libraries(drilling_e2e_test PRIVATE hvt::proc hvt::scenes nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
add_dependencies(drilling_e2e_test haptic_node vr_server)
hvt_isolate(drilling_e2e_test)
gtest_discover_tests(drilling_e2e_test
  PROPERTIES LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION} ${HVT_SESSION_TEST} DISCOVERY_TIMEOUT 60)
