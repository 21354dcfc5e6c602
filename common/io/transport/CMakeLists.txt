set(srcs src/transport.cpp src/inprocess_backend.cpp)
if(HVT_WITH_FASTDDS)
  list(APPEND srcs src/fastdds_backend.cpp)
endif()
if(HVT_WITH_CYCLONEDDS)
  list(APPEND srcs src/cyclonedds_backend.cpp)
endif()
hvt_add_library(transport SOURCES ${srcs})
target_link_libraries(hvt_transport PUBLIC hvt::core Threads::Threads)
# The vendors stay behind this seam: generated types and vendor libraries are PRIVATE.
if(HVT_WITH_FASTDDS)
  target_compile_definitions(hvt_transport PRIVATE HVT_HAVE_FASTDDS=1)
  target_link_libraries(hvt_transport PRIVATE hvt::idl_fastdds)
endif()
if(HVT_WITH_CYCLONEDDS)
  target_compile_definitions(hvt_transport PRIVATE HVT_HAVE_CYCLONEDDS=1)
  target_link_libraries(hvt_transport PRIVATE hvt::idl_cyclone)
  if(HVT_CYCLONE_RT_PATH)
    target_compile_definitions(hvt_transport PRIVATE HVT_CYCLONE_RT_PATH=1)
  endif()
endif()

hvt_add_test(transport_test SOURCES test/link_shaper_test.cpp test/vendor_test.cpp
  test/message_types_test.cpp
  LIBS hvt::transport hvt::rt hvt::alloc_counter LABELS unit)
if(TARGET transport_test)
  target_compile_definitions(transport_test PRIVATE
    HVT_SECURITY_SETUP="${PROJECT_SOURCE_DIR}/launch-scripts/security-setup")
endif()
