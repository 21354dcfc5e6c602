# Objective evaluation (thesis Ch. 5): Table 5.1 features, skill level L (5.3),
# distances (5.8–5.12) and the HMM distance (5.1–5.2). Computed by eval_logger, never by nodes.
hvt_add_library(evaluation SOURCES src/features.cpp src/distance.cpp)
target_link_libraries(hvt_evaluation PUBLIC hvt::core hvt::identification)

hvt_add_test(evaluation_test
  SOURCES test/features_test.cpp test/distance_test.cpp
  LIBS hvt::evaluation
  LABELS unit)
