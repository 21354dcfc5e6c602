# The pages in headless Chromium against running processes (web_check.py). Skipped with one
# line (exit 77) where Chromium, chromedriver or selenium cannot run.
if(NOT HVT_BUILD_TESTS)
  return()
endif()
find_program(HVT_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HVT_SYSTEM_PYTHON)
  set(HVT_SYSTEM_PYTHON python3)
endif()
add_test(NAME Browser.DashboardAndVrViewInHeadlessChromium
  COMMAND ${HVT_NETNS_EXEC} ${HVT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web_check.py --build ${PROJECT_BINARY_DIR})
set_tests_properties(Browser.DashboardAndVrViewInHeadlessChromium PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300 ${HVT_SESSION_TEST})

# Both web servers as processes against hostile requests (invalid UTF-8, huge headers, bad
# methods, no token, foreign Origin, truncated requests, garbage), on each DDS vendor; then the
# token URL and the API still answer. No browser needed.
foreach(vendor fastdds cyclonedds)
  if(vendor STREQUAL "fastdds" AND NOT HVT_WITH_FASTDDS)
    continue()
  endif()
  if(vendor STREQUAL "cyclonedds" AND NOT HVT_WITH_CYCLONEDDS)
    continue()
  endif()
  add_test(NAME Browser.HostileRequests.${vendor}
    COMMAND ${HVT_NETNS_EXEC} ${HVT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_requests.py
      --build ${PROJECT_BINARY_DIR} --dds ${vendor} --bad-user)
  set_tests_properties(Browser.HostileRequests.${vendor} PROPERTIES LABELS integration
    TIMEOUT 240)
endforeach()
