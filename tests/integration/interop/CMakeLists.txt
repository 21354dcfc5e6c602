# An outside program joins a live session (docs/interop.md): hvt_listen is C, its types are
# generated here from idl/ by Cyclone DDS's own idlc, and it links libddsc only (not
# hvt_idl_cyclone, not the transport library): what a lab's program would do.
if(NOT HVT_BUILD_TESTS OR NOT HVT_WITH_CYCLONEDDS OR NOT HVT_WITH_FASTDDS)
  return()
endif()
foreach(t haptic_node vr_server eval_logger trainer_console)
  if(NOT TARGET ${t})
    return()
  endif()
endforeach()
find_package(CycloneDDS REQUIRED)
find_program(HVT_IDLC idlc REQUIRED)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(OUTPUT ${gen}/hvt_types.c ${gen}/hvt_types.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${HVT_IDLC} -o ${gen} ${PROJECT_SOURCE_DIR}/idl/hvt_types.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/hvt_types.idl
  COMMENT "idlc hvt_types.idl (the outside client's own types)"
  VERBATIM)
add_executable(hvt_listen hvt_listen.c ${gen}/hvt_types.c)
set_target_properties(hvt_listen PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_include_directories(hvt_listen PRIVATE ${gen})
target_compile_options(hvt_listen PRIVATE -Wall -Wextra)
target_link_libraries(hvt_listen PRIVATE CycloneDDS::ddsc m)

# Its twin on the other vendor: C++ types from fastddsgen, linked to libfastrtps/libfastcdr.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(HVT_FASTDDSGEN fastddsgen REQUIRED)
set(fgen ${CMAKE_CURRENT_BINARY_DIR}/gen-fastdds)
set(fsrcs ${fgen}/hvt_types.cxx ${fgen}/hvt_types.h ${fgen}/hvt_typesPubSubTypes.cxx
          ${fgen}/hvt_typesPubSubTypes.h)
add_custom_command(OUTPUT ${fsrcs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fgen}
  COMMAND ${HVT_FASTDDSGEN} -replace -d ${fgen} ${PROJECT_SOURCE_DIR}/idl/hvt_types.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/hvt_types.idl
  COMMENT "fastddsgen hvt_types.idl (the outside client's own types)"
  VERBATIM)
add_executable(hvt_listen_fastdds hvt_listen_fastdds.cpp ${fsrcs})
target_include_directories(hvt_listen_fastdds SYSTEM PRIVATE ${fgen})
target_compile_options(hvt_listen_fastdds PRIVATE ${HVT_WARNINGS})
target_link_libraries(hvt_listen_fastdds PRIVATE fastrtps fastcdr CLI11::CLI11)

add_executable(interop_test interop_test.cpp)
target_compile_options(interop_test PRIVATE ${HVT_WARNINGS})
target_compile_definitions(interop_test PRIVATE
  HVT_LISTEN="$<TARGET_FILE:hvt_listen>" HVT_LISTEN_FASTDDS="$<TARGET_FILE:hvt_listen_fastdds>"
  HVT_HAPTIC_NODE="$<TARGET_FILE:haptic_node>"
  HVT_VR_SERVER="$<TARGET_FILE:vr_server>" HVT_EVAL_LOGGER="$<TARGET_FILE:eval_logger>"
  HVT_CONSOLE="$<TARGET_FILE:trainer_console>" HVT_INTEROP_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(interop_test PRIVATE hvt::proc hvt::core GTest::gtest GTest::gtest_main)
add_dependencies(interop_test hvt_listen hvt_listen_fastdds haptic_node vr_server eval_logger trainer_console)
gtest_discover_tests(interop_test
  PROPERTIES LABELS integration TIMEOUT 120 RESOURCE_LOCK dds_loopback DISCOVERY_TIMEOUT 60)
