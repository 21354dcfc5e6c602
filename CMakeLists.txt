cmake_minimum_required(VERSION 3.22)
project(hvt VERSION 0.1.0 LANGUAGES C CXX)

# Haptic training in virtual environments (after Esen, TU München 2007).
# One build: options pick the DDS vendors, sanitizers and benchmarks.

option(HVT_WITH_FASTDDS "Build the Fast DDS transport backend" ON)
option(HVT_WITH_CYCLONEDDS "Build the Cyclone DDS transport backend" ON)
option(HVT_BUILD_TESTS "Build the tests" ON)
option(HVT_BUILD_BENCHMARKS "Build the benchmark executables" ON)
option(HVT_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(HVT_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

if(HVT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(HVT_BUILD_FUZZERS)
  # Every library carries libFuzzer's coverage instrumentation and the sanitizers; only the
  # fuzz targets (tests/fuzz) link the libFuzzer driver.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HVT_BUILD_FUZZERS=ON needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(HVT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# hvt_add_library(<name> SOURCES <src...>) -> target hvt_<name>, alias hvt::<name>,
# public headers in include/hvt/<name>/.
function(hvt_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(hvt_${name} ${ARG_SOURCES})
  add_library(hvt::${name} ALIAS hvt_${name})
  target_include_directories(hvt_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_features(hvt_${name} PUBLIC cxx_std_17)
  target_compile_options(hvt_${name} PRIVATE ${HVT_WARNINGS})
  install(TARGETS hvt_${name} EXPORT hvtTargets)
  install(DIRECTORY include/ DESTINATION include)
endfunction()

# hvt_add_executable(<name> SOURCES <src...> LIBS <libs...>)
function(hvt_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${HVT_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()

if(HVT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# hvt_add_test(<name> SOURCES <src...> LIBS <libs...> [LABELS <labels...>])
# A GoogleTest executable; every TEST becomes a ctest entry.
function(hvt_add_test name)
  if(NOT HVT_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${HVT_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    DISCOVERY_TIMEOUT 60)
endfunction()

# The libraries sit in layer folders, lowest first; a library may link its own layer and the
# layers below it, never one above (cmake/layers.cmake checks every link at the end of the
# configure step). nodes/ (the processes) sit above every layer. docs/architecture.md.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/idl/CMakeLists.txt)
  add_subdirectory(idl)
endif()
set(HVT_LAYERS base io domain protocols loop apps)
set(HVT_SKIP "" CACHE STRING "Libraries (common/<layer>/<lib>) or nodes to leave out of this build")
include(cmake/layers.cmake)
foreach(layer IN LISTS HVT_LAYERS)
  file(GLOB lib_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/common/${layer}/*)
  list(SORT lib_dirs)
  foreach(dir IN LISTS lib_dirs)
    get_filename_component(lib ${dir} NAME)
    if(lib IN_LIST HVT_SKIP OR NOT EXISTS ${dir}/CMakeLists.txt)
      continue()
    endif()
    add_subdirectory(${dir})
  endforeach()
endforeach()
# The composing libraries (common/apps/<lib>: one process's app that other processes or the
# tests run too), above the libraries and below the processes.
file(GLOB HVT_NODE_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*)
foreach(dir IN LISTS HVT_NODE_DIRS)
  get_filename_component(node ${dir} NAME)
  if(node IN_LIST HVT_SKIP)
    continue()
  endif()
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()

hvt_check_layers()
if(HVT_BUILD_TESTS)
  add_test(NAME layer_check_rule COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/layers_test.cmake)
  set_tests_properties(layer_check_rule PROPERTIES LABELS unit)
endif()

install(EXPORT hvtTargets NAMESPACE hvt:: DESTINATION lib/cmake/hvt)
