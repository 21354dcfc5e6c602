# hvt::scenes — haptic scenes rendered in the 1 kHz loop (issue 3, "Virtual environments").
hvt_add_library(scenes SOURCES
  src/config_fields.cpp
  src/cue_sound.cpp
  src/deformable_box.cpp
  src/drilling.cpp
  src/factory.cpp
  src/fem.cpp
  src/push_button.cpp
  src/saw_blade.cpp
  src/stability.cpp
  src/two_user.cpp
  src/vr_independent_control.cpp
  src/wall.cpp)
target_link_libraries(hvt_scenes PUBLIC hvt::core Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(hvt_scenes PRIVATE src)
install(DIRECTORY config/ DESTINATION share/hvt/scenes/config)

hvt_add_test(scenes_test
  SOURCES
    test/config_test.cpp
    test/cue_sound_test.cpp
    test/deformable_box_test.cpp
    test/drilling_test.cpp
    test/fem_test.cpp
    test/push_button_test.cpp
    test/saw_blade_test.cpp
    test/stability_test.cpp
    test/two_user_test.cpp
    test/vr_independent_control_test.cpp
    test/wall_test.cpp
  LIBS hvt::scenes
  LABELS unit)
if(TARGET scenes_test)
  target_compile_definitions(scenes_test PRIVATE
    HVT_SCENES_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config"
    HVT_SCENES_README="${CMAKE_CURRENT_SOURCE_DIR}/README.md")
endif()

# Separate executable: replaces the global operator new/delete to count allocations.
hvt_add_test(scenes_no_alloc_test SOURCES test/no_alloc_test.cpp LIBS hvt::scenes LABELS unit)
