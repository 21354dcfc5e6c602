# hvt::haptic_node: the haptic node's app (HapticNodeApp), the 1 kHz loop of one user wired to
# its device, scene, strategy and topics. The haptic_node process runs it over DDS; the
# in-silico study (hvt::session_runner) runs it in-process on a virtual clock.
hvt_add_library(haptic_node SOURCES src/haptic_node_app.cpp)
target_link_libraries(hvt_haptic_node PUBLIC hvt::haptics hvt::scenes hvt::device
  hvt::transport hvt::training hvt::identification CLI11::CLI11
  # hvt::cli is header-only and not installed (haptic_node_app.hpp uses its TransportOptions).
  $<BUILD_INTERFACE:hvt::cli>)

hvt_add_test(haptic_node_app_test SOURCES test/haptic_node_app_test.cpp
  LIBS hvt::haptic_node hvt::alloc_counter LABELS unit)
