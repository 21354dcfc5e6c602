hvt_add_library(rt SOURCES src/histogram.cpp src/realtime.cpp src/alloc_counter_stub.cpp)
target_link_libraries(hvt_rt PUBLIC hvt::core Threads::Threads)

# Link into an executable to count heap allocations of armed threads (see alloc_counter.hpp).
add_library(hvt_alloc_counter OBJECT src/alloc_counter.cpp)
add_library(hvt::alloc_counter ALIAS hvt_alloc_counter)
target_include_directories(hvt_alloc_counter PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_options(hvt_alloc_counter PRIVATE ${HVT_WARNINGS})
install(TARGETS hvt_alloc_counter EXPORT hvtTargets)

hvt_add_test(rt_test SOURCES test/histogram_test.cpp test/alloc_counter_test.cpp test/realtime_test.cpp
  LIBS hvt::rt hvt::alloc_counter LABELS unit)
