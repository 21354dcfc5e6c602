hvt_add_executable(transport_probe SOURCES transport_probe.cpp
  LIBS hvt::transport CLI11::CLI11)
# Two processes, one per vendor, on loopback: every message type must cross both ways.
set(pairs)
if(HVT_WITH_FASTDDS)
  list(APPEND pairs "fastdds:fastdds")
endif()
if(HVT_WITH_CYCLONEDDS)
  list(APPEND pairs "cyclonedds:cyclonedds")
endif()
if(HVT_WITH_FASTDDS AND HVT_WITH_CYCLONEDDS)
  list(APPEND pairs "fastdds:cyclonedds")
endif()
foreach(pair IN LISTS pairs)
  string(REPLACE ":" ";" v ${pair})
  list(GET v 0 a)
  list(GET v 1 b)
  add_test(NAME integration.transport.every_type.${a}_${b}
    COMMAND ${HVT_NETNS_EXEC} ${CMAKE_CURRENT_SOURCE_DIR}/run_pair.sh $<TARGET_FILE:transport_probe> ${a} ${b})
  set_tests_properties(integration.transport.every_type.${a}_${b} PROPERTIES
    LABELS "integration" TIMEOUT 60 ${HVT_DDS_ISOLATION})
endforeach()

# The real-time state writer of each vendor (own-user partition, Cyclone serdata ring): a sink
# process of the same or the other vendor decodes every sample; zero allocations per write.
if(HVT_BUILD_TESTS)
  add_executable(realtime_writer_test realtime_writer_test.cpp)
  target_compile_options(realtime_writer_test PRIVATE ${HVT_WARNINGS})
  target_link_libraries(realtime_writer_test PRIVATE hvt::transport hvt::proc hvt::rt
    hvt::alloc_counter GTest::gtest)
  hvt_isolate(realtime_writer_test)
  gtest_discover_tests(realtime_writer_test
    PROPERTIES LABELS integration TIMEOUT 120 ${HVT_DDS_ISOLATION}
    DISCOVERY_TIMEOUT 60)
endif()
