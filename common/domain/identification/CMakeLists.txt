# Hybrid identification of trainer skill (thesis Ch. 3): K-means, WKM, SS-Imp.
hvt_add_library(identification SOURCES
  src/analysis.cpp
  src/csv.cpp
  src/fuzz_entry.cpp
  src/identify.cpp
  src/kmeans.cpp
  src/model.cpp
  src/record.cpp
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

set(IDENT_TESTDATA ${CMAKE_CURRENT_SOURCE_DIR}/test/testdata)
hvt_add_test(identification_test
  SOURCES
    test/analysis_test.cpp
    test/csv_test.cpp
    test/drilling_record_test.cpp
    test/kmeans_test.cpp
    test/model_test.cpp
    test/pushbutton_test.cpp
    test/real_recordings_test.cpp
    test/record_test.cpp
    test/regression_test.cpp
    test/signals_test.cpp
    test/simulate_test.cpp
    test/ssimp_test.cpp
    test/wall_contact_test.cpp
    test/wkm_test.cpp
  LIBS hvt::identification
  LABELS unit)
if(TARGET identification_test)
  target_compile_definitions(identification_test PRIVATE HVT_IDENT_TESTDATA_DIR="${IDENT_TESTDATA}")
endif()

if(TARGET identification_test AND OpenMP_CXX_FOUND)
  # Lets the tests vary the thread count (results must not depend on it).
  target_link_libraries(identification_test PRIVATE OpenMP::OpenMP_CXX)
endif()

# The CSV fuzz entry point on a corpus plus deterministic random mutations, with the main
# compiler (always built, so CI runs it). The libFuzzer target csv_fuzz: tests/fuzz.
hvt_add_test(identification_csv_fuzz_test
  SOURCES test/csv_fuzz_test.cpp
  LIBS hvt::identification
  LABELS unit)
if(TARGET identification_csv_fuzz_test)
  target_compile_definitions(identification_csv_fuzz_test PRIVATE
    HVT_FUZZ_CORPUS_DIR="${IDENT_TESTDATA}/fuzz_corpus")
endif()
