# hvt::session — training protocols (thesis Ch. 5) as pure state machines, used by the session
# runner (nodes/session), trainer_console and the in-silico study.
hvt_add_library(session SOURCES src/protocol.cpp src/start_gate.cpp)
target_link_libraries(hvt_session PUBLIC hvt::core)

hvt_add_test(session_test SOURCES test/protocol_test.cpp test/start_gate_test.cpp LIBS hvt::session LABELS unit)
