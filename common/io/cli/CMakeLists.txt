add_library(hvt_cli INTERFACE)
add_library(hvt::cli ALIAS hvt_cli)
target_include_directories(hvt_cli INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hvt_cli INTERFACE hvt::core hvt::transport CLI11::CLI11
  nlohmann_json::nlohmann_json)
hvt_add_test(cli_test SOURCES test/cli_test.cpp LIBS hvt::cli LABELS unit)
