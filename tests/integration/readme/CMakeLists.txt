# Every shell command block of README.md runs as written (readme_blocks.py; the markers for
# blocks that cannot run here, or run with smaller arguments: docs/tests.md). Each block in a
# fresh folder and its own network namespace; skipped (exit 77) where unshare -n is refused.
if(NOT HVT_BUILD_TESTS)
  return()
endif()
find_program(HVT_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HVT_SYSTEM_PYTHON)
  set(HVT_SYSTEM_PYTHON python3)
endif()
add_test(NAME Readme.EveryCommandBlockRunsAsWritten
  COMMAND ${HVT_NETNS_EXEC} ${HVT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readme_blocks.py
    --source ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
set_tests_properties(Readme.EveryCommandBlockRunsAsWritten PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 600 ${HVT_DDS_ISOLATION}
  ${HVT_SESSION_TEST})
