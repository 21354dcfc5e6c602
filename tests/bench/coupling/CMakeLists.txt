# coupling_bench: the coupled spring scene under delay and loss with and without TDPA, two real
# HapticLoops on the in-process transport on a virtual clock (README, "Delay, loss and
# passivity (TDPA)").
hvt_add_executable(coupling_bench
  SOURCES coupling_bench.cpp
  LIBS hvt::haptics hvt::scenes hvt::device hvt::transport CLI11::CLI11
  nlohmann_json::nlohmann_json)
if(HVT_BUILD_TESTS)
  # Smoke run: every key is written (a benchmark never asserts on its figures).
  add_test(NAME coupling_bench_smoke
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:coupling_bench>
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/coupling_bench_smoke.json
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_keys.cmake)
  set_tests_properties(coupling_bench_smoke PROPERTIES LABELS "bench;smoke" TIMEOUT 300)
endif()
