# Hybrid identification of trainer skill (thesis Ch. 3, SPEC §5): K-means, WKM, SS-Imp.
hvt_add_library(identification SOURCES
  src/analysis.cpp
  src/csv.cpp
  src/fuzz_entry.cpp
  src/identify.cpp
  src/kmeans.cpp
  src/model.cpp
  src/regression.cpp
  src/signals.cpp
  src/simulate.cpp
  src/ssimp.cpp
  src/wkm.cpp)
target_link_libraries(hvt_identification PUBLIC hvt::core Eigen3::Eigen nlohmann_json::nlohmann_json)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  # Parallel over samples and restarts; results do not depend on the thread count.
  target_link_libraries(hvt_identification PRIVATE OpenMP::OpenMP_CXX)
endif()
