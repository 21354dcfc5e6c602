hvt_add_library(device SOURCES src/simulated_display.cpp src/simulated_operator.cpp
  src/simulated_student.cpp src/simulated_trainer.cpp src/population.cpp src/kinematics.cpp)
target_link_libraries(hvt_device PUBLIC hvt::core Eigen3::Eigen nlohmann_json::nlohmann_json)
hvt_add_test(device_test SOURCES test/simulated_display_test.cpp test/simulated_operator_test.cpp
  test/simulated_people_test.cpp test/kinematics_test.cpp
  LIBS hvt::device hvt::rt hvt::alloc_counter LABELS unit)
