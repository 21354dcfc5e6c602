# vr_server: the collision server. The server itself is the library hvt::vr
# (common/apps/vr; the in-silico study runs it on the in-process transport); this folder holds
# the process's own 3D view (--http; its page is compiled in) and main.cpp.
add_library(hvt_vr_web STATIC vr_web.cpp)
target_include_directories(hvt_vr_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(hvt_vr_web PRIVATE ${HVT_WARNINGS})
# meshoptimizer (Debian's libmeshoptimizer-dev) reduces the meshes the view draws.
find_path(MESHOPTIMIZER_INCLUDE_DIR meshoptimizer.h REQUIRED)
find_library(MESHOPTIMIZER_LIBRARY meshoptimizer REQUIRED)
target_include_directories(hvt_vr_web PRIVATE ${MESHOPTIMIZER_INCLUDE_DIR})
target_link_libraries(hvt_vr_web PUBLIC hvt::vr hvt::web hvt::scenes hvt::training
  PRIVATE ${MESHOPTIMIZER_LIBRARY})
hvt_embed_asset(hvt_vr_web ${CMAKE_CURRENT_SOURCE_DIR}/web/view.html kVrViewHtml)

hvt_add_executable(vr_server SOURCES main.cpp
  LIBS hvt::vr hvt_vr_web hvt::alloc_counter hvt::cli)
if(TARGET latency_bench)
  add_dependencies(latency_bench vr_server)  # latency_bench --vr-server runs it
endif()

hvt_add_test(vr_web_test SOURCES test/vr_web_test.cpp LIBS hvt_vr_web hvt::collision LABELS unit)
