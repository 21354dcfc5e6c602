# hvt::training — training strategies of thesis Ch. 4 and the trainer model as a device
# (§4.3).
hvt_add_library(training SOURCES
  src/params.cpp
  src/reference_models.cpp
  src/reaction_estimator.cpp
  src/strategies.cpp
  src/strategy_runner.cpp
  src/trainer_model_device.cpp)
target_link_libraries(hvt_training PUBLIC hvt::scenes hvt::device hvt::identification hvt::core
  Eigen3::Eigen)

hvt_add_test(training_test
  SOURCES
    test/closed_loop_test.cpp
    test/params_test.cpp
    test/reaction_estimator_test.cpp
    test/registry_test.cpp
    test/strategies_test.cpp
    test/strategy_runner_test.cpp
    test/trainer_model_device_test.cpp
  LIBS hvt::training
  LABELS unit)
if(TARGET training_test)
  target_compile_definitions(training_test PRIVATE
    HVT_TRAINING_README="${CMAKE_CURRENT_SOURCE_DIR}/README.md")
endif()

# Separate executable: the counting allocator replaces malloc for the whole program.
hvt_add_test(training_no_alloc_test SOURCES test/no_alloc_test.cpp
  LIBS hvt::training hvt::rt hvt::alloc_counter LABELS unit)
