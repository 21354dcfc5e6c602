# Runs training_bench --smoke and checks that common/protocols/training/README.md's §4.3.3 table is
# table_from_json.py's output for the bench's JSON (the figures are deterministic).
execute_process(COMMAND ${BENCH} --smoke --json ${OUT} OUTPUT_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "training_bench exited with ${rc}")
endif()
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${OUT} --check ${README} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "table_from_json.py --check exited with ${rc}")
endif()
