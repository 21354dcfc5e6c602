# haptic_node: the 1 kHz loop of one user. The wiring is an app object (haptic_node_app) so
# that tests build it in-process; main.cpp only forwards.
add_library(hvt_haptic_node_app STATIC haptic_node_app.cpp)
target_include_directories(hvt_haptic_node_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_haptic_node_app PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_haptic_node_app PUBLIC hvt::haptics hvt::scenes hvt::device
  hvt::transport hvt::cli hvt::training hvt::identification CLI11::CLI11)

hvt_add_executable(haptic_node SOURCES main.cpp
  # Counts heap allocations of the loop thread after start-up, reported on exit.
  LIBS hvt_haptic_node_app hvt::alloc_counter)

hvt_add_test(haptic_node_app_test SOURCES test/haptic_node_app_test.cpp
  LIBS hvt_haptic_node_app hvt::alloc_counter LABELS unit)
