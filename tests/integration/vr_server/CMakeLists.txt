if(NOT HVT_BUILD_TESTS OR NOT TARGET vr_server OR NOT HVT_WITH_CYCLONEDDS)
  return()
endif()
add_executable(vr_server_test vr_server_test.cpp)
target_compile_options(vr_server_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(vr_server_test PRIVATE HVT_VR_SERVER="$<TARGET_FILE:vr_server>"
  HVT_TESTDATA="${PROJECT_SOURCE_DIR}/common/domain/collision/test/testdata")
target_link_libraries(vr_server_test PRIVATE hvt::proc hvt::transport nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
add_dependencies(vr_server_test vr_server)
hvt_isolate(vr_server_test)
gtest_discover_tests(vr_server_test
  PROPERTIES LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION} DISCOVERY_TIMEOUT 60)
