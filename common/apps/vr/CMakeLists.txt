# hvt::vr: the collision server (VrServer: pose -> contact query -> Contact per user,
# SceneState at 60 Hz). The vr_server process runs it over DDS; the in-silico study
# (hvt::session_runner) runs it on the in-process transport; the fuzzers feed pose_contact.
hvt_add_library(vr SOURCES src/pose_contact.cpp src/vr_server_app.cpp)
target_link_libraries(hvt_vr PUBLIC hvt::collision hvt::core hvt::transport hvt::rt
  nlohmann_json::nlohmann_json)
