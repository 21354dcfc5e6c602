hvt_add_library(core SOURCES src/error.cpp src/input_file.cpp src/messages.cpp)
target_link_libraries(hvt_core PUBLIC Eigen3::Eigen)
hvt_add_test(core_test SOURCES test/error_test.cpp test/input_file_test.cpp LIBS hvt::core LABELS unit)
