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
  COMMAND ${HVT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web_check.py --build ${PROJECT_BINARY_DIR})
set_tests_properties(Browser.DashboardAndVrViewInHeadlessChromium PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300)
