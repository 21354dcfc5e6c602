hvt_add_library(haptics SOURCES src/haptic_loop.cpp src/loop_frame.cpp src/loop_stats.cpp
  src/peer_validation.cpp src/recorder.cpp src/cue_stream.cpp src/peer_tracker.cpp
  src/event_reporter.cpp src/training_control.cpp)
target_link_libraries(hvt_haptics PUBLIC hvt::core hvt::rt hvt::device hvt::transport hvt::scenes
  hvt::coupling hvt::training nlohmann_json::nlohmann_json)
hvt_add_test(haptics_test SOURCES test/peer_validation_test.cpp test/haptic_loop_test.cpp
  test/cue_stream_test.cpp test/recorder_test.cpp test/peer_tracker_test.cpp
  test/fault_test.cpp test/coupling_loop_test.cpp test/loop_frame_test.cpp
  LIBS hvt::haptics hvt::alloc_counter LABELS unit)
