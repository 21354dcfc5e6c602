# session: the headless session runner and the in-silico study. The logic is the library
# hvt::session_runner (common/apps/session_runner), which trainer_console and the tests use
# in-process too; main.cpp only forwards.
hvt_add_executable(session SOURCES main.cpp LIBS hvt::session_runner hvt::alloc_counter)
