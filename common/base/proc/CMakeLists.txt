hvt_add_library(proc SOURCES src/process.cpp)
target_link_libraries(hvt_proc PUBLIC hvt::core)
