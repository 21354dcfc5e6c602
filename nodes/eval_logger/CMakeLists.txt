# eval_logger: records every topic into SQLite, evaluates trials (hvt::evaluation), publishes
# TrialResult; export (CSV, MATLAB .mat via libmatio) and report (SVG). The logic is a small
# library so that tests and the bench can call it in-process; main.cpp only wires it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET GLOBAL sqlite3)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)

add_library(hvt_eval_logger_app STATIC store.cpp eval_logger_app.cpp export_report.cpp
  recompute.cpp)
target_include_directories(hvt_eval_logger_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_eval_logger_app PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_eval_logger_app PUBLIC hvt::evaluation hvt::plot hvt::transport PkgConfig::SQLITE3
  nlohmann_json::nlohmann_json PRIVATE PkgConfig::MATIO)

hvt_add_executable(eval_logger SOURCES main.cpp LIBS hvt_eval_logger_app hvt::cli)

hvt_add_test(eval_logger_test
  SOURCES test/store_test.cpp test/eval_logger_app_test.cpp
  LIBS hvt_eval_logger_app PkgConfig::MATIO
  LABELS unit)
