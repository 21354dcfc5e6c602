hvt_add_executable(vr_server SOURCES main.cpp vr_server_app.cpp
  LIBS hvt::collision hvt::transport hvt::rt hvt::cli nlohmann_json::nlohmann_json)
