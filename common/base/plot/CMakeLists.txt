# hvt::plot — a small SVG plot writer (lines, grouped bars, reference lines) for the session
# report (eval_logger) and the in-silico study (session study). No dependencies.
hvt_add_library(plot SOURCES src/svg_plot.cpp)
hvt_add_test(plot_test SOURCES test/svg_plot_test.cpp LIBS hvt::plot LABELS unit)
