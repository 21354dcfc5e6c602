hvt_add_executable(vr_server SOURCES main.cpp vr_server_app.cpp
  LIBS hvt::collision hvt::transport hvt::rt hvt::alloc_counter hvt::cli
  nlohmann_json::nlohmann_json)
if(TARGET latency_bench)
  add_dependencies(latency_bench vr_server)  # latency_bench --vr-server runs it
endif()
