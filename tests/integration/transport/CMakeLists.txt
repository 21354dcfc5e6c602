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
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pair.sh $<TARGET_FILE:transport_probe> ${a} ${b})
  set_tests_properties(integration.transport.every_type.${a}_${b} PROPERTIES
    LABELS "integration" TIMEOUT 60 RESOURCE_LOCK dds_loopback)
endforeach()
