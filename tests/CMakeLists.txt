# Integration tests (multi-process, loopback) and benchmark executables.
# Unit tests live beside their library in common/<lib>/test/.

# Isolation of the DDS tests (issue 23). With HVT_TEST_NETNS=ON every integration test runs in
# its own network namespace (launch-scripts/netns-exec: `unshare -n`, loopback up), so ctest -j
# runs them side by side; with it OFF they share the host's loopback and take the lock
# dds_loopback (one at a time). The default is ON where `unshare -n` works (root).
# In a test folder:
#   hvt_isolate(<gtest executable>)              before gtest_discover_tests: the launcher
#   add_test(NAME .. COMMAND ${HVT_NETNS_EXEC} <command...>)   for a script test
#   PROPERTIES ... ${HVT_DDS_ISOLATION}          the lock when not isolated, else nothing
if(NOT DEFINED HVT_TEST_NETNS)
  execute_process(COMMAND unshare -n true RESULT_VARIABLE _hvt_netns_rc OUTPUT_QUIET
    ERROR_QUIET)
  if(_hvt_netns_rc EQUAL 0)
    set(_hvt_netns_default ON)
  else()
    set(_hvt_netns_default OFF)
  endif()
  option(HVT_TEST_NETNS "Run each integration test in its own network namespace (parallel)"
    ${_hvt_netns_default})
endif()
if(HVT_TEST_NETNS)
  set(HVT_NETNS_EXEC ${PROJECT_SOURCE_DIR}/launch-scripts/netns-exec)
  set(HVT_DDS_ISOLATION "")
else()
  set(HVT_NETNS_EXEC "")
  set(HVT_DDS_ISOLATION RESOURCE_LOCK dds_loopback)
endif()
# A test that runs a whole session (several processes with 1 kHz loops) and checks what it
# stored or answered in a fixed run time needs two cores of its own: PROCESSORS 2, so on 2 cores
# ctest -j runs it alone (beside another session, 2 of 7 such tests lost samples at load 12–16).
set(HVT_SESSION_TEST PROCESSORS 2)
function(hvt_isolate target)
  if(HVT_TEST_NETNS)
    set_target_properties(${target} PROPERTIES CROSSCOMPILING_EMULATOR ${HVT_NETNS_EXEC})
  endif()
endfunction()
foreach(group integration bench)
  file(GLOB dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*)
  foreach(dir IN LISTS dirs)
    get_filename_component(leaf ${dir} NAME)
    if(leaf IN_LIST HVT_SKIP)
      continue()
    endif()
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
      if(group STREQUAL "bench" AND NOT HVT_BUILD_BENCHMARKS)
        continue()
      endif()
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
# Fuzz targets and their corpus-and-mutation tests (always; libFuzzer targets with clang).
add_subdirectory(fuzz)
