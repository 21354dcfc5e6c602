# Integration tests (multi-process, loopback) and benchmark executables.
# Unit tests live beside their library in common/<lib>/test/.
foreach(group integration bench)
  file(GLOB dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*)
  foreach(dir IN LISTS dirs)
    get_filename_component(leaf ${dir} NAME)
    if(leaf IN_LIST HVT_SKIP)
      continue()
    endif()
    if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
      if(group STREQUAL "bench" AND NOT HVT_BUILD_BENCHMARKS)
        continue()
      endif()
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
# Fuzz targets and their corpus-and-mutation tests (always; libFuzzer targets with clang).
add_subdirectory(fuzz)
