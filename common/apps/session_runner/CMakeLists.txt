# hvt::session_runner: the headless session runner (a training protocol over DDS) and the
# in-silico study (the haptic node and collision server apps in-process on a virtual clock).
# The session process and trainer_console use it.
hvt_add_library(session_runner SOURCES src/session_runner.cpp src/study.cpp src/virtual_pair.cpp)
target_link_libraries(hvt_session_runner PUBLIC hvt::session hvt::transport hvt::training
  hvt::evaluation hvt::plot hvt::haptic_node hvt::vr CLI11::CLI11
  $<BUILD_INTERFACE:hvt::cli>)  # header-only, not installed
target_compile_definitions(hvt_session_runner PRIVATE
  HVT_MODELS_DIR="${PROJECT_SOURCE_DIR}/common/protocols/training/models")

# Mid-trial strategy switches on the real loop objects (docs/measurements/switches.md).
hvt_add_executable(switch_bench SOURCES test/switch_bench.cpp LIBS hvt::session_runner)
target_include_directories(switch_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
hvt_add_test(switches_test SOURCES test/switches_test.cpp LIBS hvt::session_runner LABELS unit)
if(TARGET switches_test)
  target_include_directories(switches_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
endif()
