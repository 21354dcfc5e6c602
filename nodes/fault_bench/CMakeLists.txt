hvt_add_executable(fault_bench SOURCES main.cpp fault_scenarios.cpp
  LIBS hvt::proc hvt::cli hvt::core nlohmann_json::nlohmann_json)
add_dependencies(fault_bench haptic_node vr_server)
