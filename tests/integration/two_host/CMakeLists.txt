# Two network namespaces joined by veth: the LAN discovery path (--lan, unicast peers) between
# a Cyclone DDS trainer and a Fast DDS student. Skipped (77) where ip netns is not permitted.
if(NOT HVT_BUILD_TESTS OR NOT HVT_WITH_FASTDDS OR NOT HVT_WITH_CYCLONEDDS)
  return()
endif()
foreach(pair "cyclonedds;fastdds" "fastdds;fastdds" "cyclonedds;cyclonedds")
  list(GET pair 0 a)
  list(GET pair 1 b)
  add_test(NAME integration.two_host.${a}_${b}
    COMMAND ${PROJECT_SOURCE_DIR}/launch-scripts/two-host --duration 3 --trainer-dds ${a} --student-dds ${b})
  set_tests_properties(integration.two_host.${a}_${b} PROPERTIES
    ENVIRONMENT "HVT_HAPTIC_NODE=$<TARGET_FILE:haptic_node>"
    LABELS integration TIMEOUT 60 SKIP_RETURN_CODE 77 RESOURCE_LOCK dds_loopback)
endforeach()
# The same LAN path with 10 % of the UDP packets dropped by nft in each namespace (issue 10,
# part 4): the peer exchange of the spring scene survives and the loop counts the loss.
add_test(NAME integration.two_host.loss10
  COMMAND ${PROJECT_SOURCE_DIR}/launch-scripts/two-host --duration 3 --trainer-dds cyclonedds
    --student-dds fastdds --loss 10 --scene spring)
set_tests_properties(integration.two_host.loss10 PROPERTIES
  ENVIRONMENT "HVT_HAPTIC_NODE=$<TARGET_FILE:haptic_node>"
  LABELS integration TIMEOUT 60 SKIP_RETURN_CODE 77 RESOURCE_LOCK dds_loopback)
