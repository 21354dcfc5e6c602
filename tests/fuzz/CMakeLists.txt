# Every input, fuzzed (issue 10, part 6). The entry points (fuzz_entries.hpp) are shared by
#  - fuzz_inputs_test (any compiler, label unit): the seed corpora in */testdata plus a few
#    thousand deterministic mutations per input kind;
#  - the libFuzzer targets <name>_fuzz (HVT_BUILD_FUZZERS=ON, clang), all built by hvt_fuzzers.
# A build without fuzzers gets the ctest fuzz_libfuzzer_build, which configures one clang
# sub-build of this source tree (fuzzers only, no DDS vendor) and builds hvt_fuzzers once, and
# fuzz_libfuzzer_<name>, which run each target for a few seconds on a copy of its corpus.
# Both skip (ctest SKIP, "HVT_SKIP:") when clang++ or its libFuzzer runtime is missing.
foreach(lib hvt_scenes hvt_identification hvt_collision hvt_haptics hvt_vr
    hvt_console_app hvt_vr_web)
  if(NOT TARGET ${lib})
    message(STATUS "fuzz targets: ${lib} is not built (HVT_SKIP); skipped")
    return()
  endif()
endforeach()

add_library(hvt_fuzz_entries STATIC
  scene_run.cpp
  scenes/scene_config_entry.cpp
  identification/model_entry.cpp
  collision/mesh_entry.cpp
  dds/dds_sample_entry.cpp
  web/web_entry.cpp)
target_include_directories(hvt_fuzz_entries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_fuzz_entries PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_fuzz_entries PUBLIC hvt::scenes hvt::identification hvt::collision
  hvt::haptics hvt_vr hvt_console_app hvt_vr_web)

hvt_add_test(fuzz_inputs_test SOURCES fuzz_inputs_test.cpp LIBS hvt_fuzz_entries LABELS unit
  TIMEOUT 120)
if(TARGET fuzz_inputs_test)
  target_compile_definitions(fuzz_inputs_test PRIVATE
    HVT_FUZZ_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

# name | libFuzzer source | seed corpus
set(HVT_FUZZERS
  "csv|identification/csv_fuzz.cpp|${PROJECT_SOURCE_DIR}/common/domain/identification/test/testdata/fuzz_corpus"
  "model|identification/model_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/identification/testdata"
  "scene_config|scenes/scene_config_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/scenes/testdata"
  "mesh|collision/mesh_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/collision/testdata"
  "dds_sample|dds/dds_sample_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/dds/testdata"
  "web_request|web/web_request_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/web/testdata/request"
  "web_dds|web/web_dds_fuzz.cpp|${CMAKE_CURRENT_SOURCE_DIR}/web/testdata/dds")
set(HVT_FUZZ_SECONDS 5 CACHE STRING "Run time of each libFuzzer ctest [s]")

if(HVT_BUILD_FUZZERS)
  add_custom_target(hvt_fuzzers)
  foreach(f IN LISTS HVT_FUZZERS)
    string(REPLACE "|" ";" f "${f}")
    list(GET f 0 name)
    list(GET f 1 source)
    add_executable(${name}_fuzz ${source})
    target_link_libraries(${name}_fuzz PRIVATE hvt_fuzz_entries)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    add_dependencies(hvt_fuzzers ${name}_fuzz)
  endforeach()
endif()

if(NOT HVT_BUILD_TESTS)
  return()
endif()
set(_sub ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer)
if(NOT HVT_BUILD_FUZZERS)
  find_program(HVT_CLANGXX NAMES clang++ clang++-14)
  find_program(HVT_CLANG NAMES clang clang-14)
  add_test(NAME fuzz_libfuzzer_build
    COMMAND ${CMAKE_COMMAND}
      -DCLANG=${HVT_CLANG} -DCLANGXX=${HVT_CLANGXX}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${_sub}
      "-DGENERATOR=${CMAKE_GENERATOR}" "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/libfuzzer_build.cmake)
  set_tests_properties(fuzz_libfuzzer_build PROPERTIES LABELS "unit;fuzz" TIMEOUT 3600
    FIXTURES_SETUP hvt_libfuzzer SKIP_REGULAR_EXPRESSION "HVT_SKIP:"
    COST 10000)  # the longest unit test: ctest -j starts it first, even without a history
endif()
foreach(f IN LISTS HVT_FUZZERS)
  string(REPLACE "|" ";" f "${f}")
  list(GET f 0 name)
  list(GET f 2 corpus)
  if(HVT_BUILD_FUZZERS)
    set(binary $<TARGET_FILE:${name}_fuzz>)
  else()
    set(binary ${_sub}/tests/fuzz/${name}_fuzz)
  endif()
  add_test(NAME fuzz_libfuzzer_${name}
    COMMAND ${CMAKE_COMMAND} -DBINARY=${binary} -DCORPUS=${corpus}
      -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_run/${name} -DSECONDS=${HVT_FUZZ_SECONDS}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_libfuzzer.cmake)
  set_tests_properties(fuzz_libfuzzer_${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT 120
    SKIP_REGULAR_EXPRESSION "HVT_SKIP:")
  if(NOT HVT_BUILD_FUZZERS)
    set_tests_properties(fuzz_libfuzzer_${name} PROPERTIES FIXTURES_REQUIRED hvt_libfuzzer)
  endif()
endforeach()
