# hvt::coupling — passivity of the user–user coupling under delay and loss (issue 10, part 4).
hvt_add_library(coupling SOURCES src/tdpa.cpp)
target_link_libraries(hvt_coupling PUBLIC hvt::core Eigen3::Eigen)

hvt_add_test(coupling_test SOURCES test/tdpa_test.cpp test/closed_loop_test.cpp
  LIBS hvt::coupling hvt::transport hvt::device hvt::scenes hvt::rt hvt::alloc_counter
  LABELS unit)
