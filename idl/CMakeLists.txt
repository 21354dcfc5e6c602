# Type code is generated at build time from idl/*.idl — never committed.
#   hvt_idl_fastdds : fastddsgen C++ types + PubSubTypes (namespace hvt::msg)
#   hvt_idl_cyclone : idlc C types + topic descriptors (hvt_msg_*)
# Only transport backends and nodes link these (generated types stay at the edge).
set(HVT_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/hvt_types.idl)

if(HVT_WITH_FASTDDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen/fastdds)
  set(srcs)
  foreach(idl IN LISTS HVT_IDL_FILES)
    get_filename_component(base ${idl} NAME_WE)
    set(gen ${out}/${base}.cxx ${out}/${base}.h ${out}/${base}PubSubTypes.cxx
            ${out}/${base}PubSubTypes.h)
    add_custom_command(OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${FASTDDSGEN} -replace -d ${out} ${idl}
      DEPENDS ${idl}
      COMMENT "fastddsgen ${base}.idl"
      VERBATIM)
    list(APPEND srcs ${gen})
  endforeach()
  add_library(hvt_idl_fastdds STATIC ${srcs})
  add_library(hvt::idl_fastdds ALIAS hvt_idl_fastdds)
  target_include_directories(hvt_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>)
  target_link_libraries(hvt_idl_fastdds PUBLIC fastrtps fastcdr)
endif()

if(HVT_WITH_CYCLONEDDS)
  find_package(CycloneDDS REQUIRED)
  # The real-time state writer (common/io/transport, cyclonedds_backend.cpp) refills serdata of
  # the default sertype in place: 0.10 internals, tested on this version only. Any other
  # version builds the allocating dds_write path and the haptic loop falls back to its
  # hand-off thread (saying so in one line).
  set(HVT_CYCLONE_RT_VERSION 0.10.2)
  if(CycloneDDS_VERSION VERSION_EQUAL HVT_CYCLONE_RT_VERSION)
    set(HVT_CYCLONE_RT_PATH ON CACHE INTERNAL "")
  else()
    set(HVT_CYCLONE_RT_PATH OFF CACHE INTERNAL "")
    message(WARNING "Cyclone DDS ${CycloneDDS_VERSION}: the real-time state writer needs "
                    "${HVT_CYCLONE_RT_VERSION}; the haptic loop will publish through a thread")
  endif()
  find_program(HVT_IDLC idlc REQUIRED)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/gen/cyclonedds)
  set(srcs)
  foreach(idl IN LISTS HVT_IDL_FILES)
    get_filename_component(base ${idl} NAME_WE)
    set(gen ${out}/${base}.c ${out}/${base}.h)
    add_custom_command(OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
      COMMAND ${HVT_IDLC} -Wno-implicit-extensibility -o ${out} ${idl}
      DEPENDS ${idl}
      COMMENT "idlc ${base}.idl"
      VERBATIM)
    list(APPEND srcs ${gen})
  endforeach()
  add_library(hvt_idl_cyclone STATIC ${srcs})
  add_library(hvt::idl_cyclone ALIAS hvt_idl_cyclone)
  target_include_directories(hvt_idl_cyclone SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/gen>)
  target_link_libraries(hvt_idl_cyclone PUBLIC CycloneDDS::ddsc)
endif()

foreach(t hvt_idl_fastdds hvt_idl_cyclone)
  if(TARGET ${t})
    install(TARGETS ${t} EXPORT hvtTargets)
  endif()
endforeach()
