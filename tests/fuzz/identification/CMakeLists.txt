# libFuzzer target for the identification CSV reader (HVT_BUILD_FUZZERS=ON, clang). The library
# sources it exercises are compiled into the target so that they carry the fuzzer's coverage
# instrumentation. Run: identification_csv_fuzz common/identification/test/testdata/fuzz_corpus
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "identification_csv_fuzz: needs clang (CMAKE_CXX_COMPILER=clang++); skipped")
  return()
endif()
set(_ident ${PROJECT_SOURCE_DIR}/common/identification)
add_executable(identification_csv_fuzz
  csv_fuzz.cpp
  ${_ident}/src/csv.cpp
  ${_ident}/src/fuzz_entry.cpp
  ${_ident}/src/regression.cpp
  ${_ident}/src/signals.cpp)
target_include_directories(identification_csv_fuzz PRIVATE ${_ident}/include)
target_compile_options(identification_csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(identification_csv_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(identification_csv_fuzz PRIVATE hvt::core Eigen3::Eigen
  nlohmann_json::nlohmann_json)
