# libFuzzer target for the identification CSV reader (HVT_BUILD_FUZZERS=ON, clang).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "identification_csv_fuzz: needs clang (CMAKE_CXX_COMPILER=clang++); skipped")
  return()
endif()
add_executable(identification_csv_fuzz csv_fuzz.cpp)
target_compile_options(identification_csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(identification_csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(identification_csv_fuzz PRIVATE hvt::identification)
