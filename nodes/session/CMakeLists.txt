# session: the headless session runner and the in-silico study. The logic is a small library
# so that trainer_console and tests use it in-process; main.cpp only forwards.
add_library(hvt_session_runner STATIC session_runner.cpp study.cpp)
target_include_directories(hvt_session_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_session_runner PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_session_runner PUBLIC hvt::session hvt::transport hvt::training
  hvt::evaluation hvt::plot hvt_haptic_node_app hvt_vr_server_app hvt::cli CLI11::CLI11)

hvt_add_executable(session SOURCES main.cpp LIBS hvt_session_runner hvt::alloc_counter)
target_compile_definitions(hvt_session_runner PRIVATE
  HVT_MODELS_DIR="${PROJECT_SOURCE_DIR}/common/protocols/training/models")

# Mid-trial strategy switches on the real loop objects (docs/measurements/switches.md).
hvt_add_executable(switch_bench SOURCES test/switch_bench.cpp LIBS hvt_session_runner)
target_include_directories(switch_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
hvt_add_test(switches_test SOURCES test/switches_test.cpp LIBS hvt_session_runner LABELS unit)
if(TARGET switches_test)
  target_include_directories(switches_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
