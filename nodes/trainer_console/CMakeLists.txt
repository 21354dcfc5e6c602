# trainer_console: the trainer's console (browser dashboard, or terminal mode). The logic is a
# small library so that tests call it in-process; main.cpp only forwards.
add_library(hvt_console_app STATIC console_commands.cpp console_app.cpp console_web.cpp)
target_include_directories(hvt_console_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_console_app PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_console_app PUBLIC hvt::transport hvt::training hvt::session
  hvt::scenes hvt::web hvt::session_runner hvt::cli CLI11::CLI11)
hvt_embed_asset(hvt_console_app ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard.html kDashboardHtml)

hvt_add_executable(trainer_console SOURCES main.cpp LIBS hvt_console_app)

hvt_add_test(console_commands_test SOURCES test/console_commands_test.cpp LIBS hvt_console_app
  LABELS unit)
hvt_add_test(console_app_test SOURCES test/console_app_test.cpp LIBS hvt_console_app
  LABELS unit)
hvt_add_test(console_web_test SOURCES test/console_web_test.cpp LIBS hvt_console_app
  LABELS unit)
