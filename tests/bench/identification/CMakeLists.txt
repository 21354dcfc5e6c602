hvt_add_executable(identification_bench SOURCES identification_bench.cpp
  LIBS hvt::identification nlohmann_json::nlohmann_json)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(identification_bench PRIVATE OpenMP::OpenMP_CXX)
endif()
# Reproduces the thesis-vs-ours tables of common/identification/README.md.
hvt_add_executable(identification_tables SOURCES identification_tables.cpp
  LIBS hvt::identification)
