# haptic_node: the 1 kHz loop of one user. The wiring is the app library hvt::haptic_node
# (common/apps/haptic_node) so that tests and the study build it in-process; main.cpp only
# forwards.
hvt_add_executable(haptic_node SOURCES main.cpp
  # Counts heap allocations of the loop thread after start-up, reported on exit.
  LIBS hvt::haptic_node hvt::alloc_counter)
