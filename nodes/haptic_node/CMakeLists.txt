hvt_add_executable(haptic_node SOURCES main.cpp
  LIBS hvt::haptics hvt::scenes hvt::device hvt::transport hvt::cli
  # Counts heap allocations of the loop thread after start-up, reported on exit.
  hvt::alloc_counter)
