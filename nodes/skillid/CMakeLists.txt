# skillid: the identification command-line tool. The logic is a small library so that tests can
# call it in-process; main.cpp only forwards.
add_library(hvt_skillid_app STATIC skillid_app.cpp)
target_include_directories(hvt_skillid_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_skillid_app PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_skillid_app PUBLIC hvt::identification PRIVATE CLI11::CLI11 hvt::cli)

hvt_add_executable(skillid SOURCES main.cpp LIBS hvt_skillid_app)

hvt_add_test(skillid_cli_test SOURCES test/skillid_cli_test.cpp LIBS hvt_skillid_app
  LABELS unit)
if(TARGET skillid_cli_test)
  # The integration tests run the real binary.
  target_compile_definitions(skillid_cli_test PRIVATE SKILLID_PATH="$<TARGET_FILE:skillid>"
    HVT_IDENT_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/common/domain/identification/test/testdata")
  add_dependencies(skillid_cli_test skillid)
endif()
