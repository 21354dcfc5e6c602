hvt_add_executable(latency_bench SOURCES main.cpp
  LIBS hvt::rt hvt::proc hvt::transport hvt::cli nlohmann_json::nlohmann_json)
add_dependencies(latency_bench haptic_node)
