# hvt::web — HTTP and WebSocket for the processes' pages, through Debian's civetweb.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
hvt_add_library(web SOURCES src/server.cpp)
target_include_directories(hvt_web PRIVATE ${CIVETWEB_INCLUDE_DIR})
# nlohmann is public: hvt/web/json.hpp (Dump, Quote) is how every page's JSON is written.
target_link_libraries(hvt_web PUBLIC hvt::core Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE ${CIVETWEB_LIBRARY})

hvt_add_test(web_test SOURCES test/server_test.cpp LIBS hvt::web ${CIVETWEB_LIBRARY}
  LABELS unit)
if(TARGET web_test)
  target_include_directories(web_test PRIVATE ${CIVETWEB_INCLUDE_DIR})
endif()

# hvt_embed_asset(<target> <file> <symbol>): compiles <file> into <target> as
# `extern const char <symbol>[]` (a page or script the process serves without a path on disk).
function(hvt_embed_asset target file symbol)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${symbol}.cpp)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${file} -DOUT=${out} -DSYMBOL=${symbol}
      -P ${PROJECT_SOURCE_DIR}/common/io/web/embed.cmake
    DEPENDS ${file} ${PROJECT_SOURCE_DIR}/common/io/web/embed.cmake
    COMMENT "Embedding ${file}")
  target_sources(${target} PRIVATE ${out})
endfunction()
