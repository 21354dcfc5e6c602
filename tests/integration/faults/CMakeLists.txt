# Faults as processes: fault_bench kills, restarts and duplicates real haptic_node and
# vr_server processes on loopback; the test asserts on what the watchdogs guarantee.
if(NOT HVT_BUILD_TESTS OR NOT HVT_WITH_CYCLONEDDS)
  return()
endif()
add_executable(faults_test faults_test.cpp)
target_compile_options(faults_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(faults_test PRIVATE HVT_FAULT_BENCH="$<TARGET_FILE:fault_bench>")
target_link_libraries(faults_test PRIVATE hvt::proc nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main)
add_dependencies(faults_test fault_bench)
hvt_isolate(faults_test)
gtest_discover_tests(faults_test
  PROPERTIES LABELS integration TIMEOUT 300 ${HVT_DDS_ISOLATION} ${HVT_SESSION_TEST}
  DISCOVERY_TIMEOUT 60)
