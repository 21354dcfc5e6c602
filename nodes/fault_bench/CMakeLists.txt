# The scenarios and their figures are a small library so that the unit test reads synthetic
# records through the same code as the bench.
add_library(hvt_fault_scenarios STATIC fault_scenarios.cpp)
target_include_directories(hvt_fault_scenarios PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_fault_scenarios PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_fault_scenarios PUBLIC hvt::proc hvt::core nlohmann_json::nlohmann_json)

hvt_add_executable(fault_bench SOURCES main.cpp LIBS hvt_fault_scenarios hvt::cli)
add_dependencies(fault_bench haptic_node vr_server)

hvt_add_test(display_step_test SOURCES test/display_step_test.cpp LIBS hvt_fault_scenarios
  hvt::device LABELS unit)
