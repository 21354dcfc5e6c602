# Runs latency_bench briefly and checks the JSON keys the issue names.

# Runs latency_bench with `args` (JSON to `json_out`), fails naming `what` if it exits non-zero,
# and leaves the JSON text in the caller's variable `j`.
function(run_bench what json_out)
  execute_process(COMMAND ${BENCH} ${ARGN} --json ${json_out}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "latency_bench${what} failed (${rc}): ${out} ${err}")
  endif()
  file(READ ${json_out} text)
  set(j "${text}" PARENT_SCOPE)
endfunction()

# Fails naming `what` and the key if any of the ;-paths in ARGN is missing from `json`.
function(require_keys what json)
  foreach(path IN LISTS ARGN)
    string(JSON v ERROR_VARIABLE e GET "${json}" ${path})
    if(e)
      message(FATAL_ERROR "${what}missing key ${path}: ${e}")
    endif()
  endforeach()
endfunction()

run_bench("" ${OUT} --duration 2 --pairs cyclonedds_cyclonedds --no-rt --quiet)
set(p "pairs\;cyclonedds_cyclonedds")
require_keys("" "${j}"
    "${p}\;oneway_us\;p50" "${p}\;oneway_us\;p90" "${p}\;oneway_us\;p99" "${p}\;oneway_us\;p999"
    "${p}\;oneway_us\;max" "${p}\;age_at_use_us\;p50" "${p}\;age_at_use_us\;p99"
    "${p}\;age_at_use_us\;max" "${p}\;period_jitter_us\;p50" "${p}\;period_jitter_us\;p99"
    "${p}\;period_jitter_us\;max" "${p}\;missed_deadlines" "${p}\;lost" "${p}\;loop_allocations")
string(JSON allocs GET "${j}" pairs cyclonedds_cyclonedds loop_allocations)
if(NOT allocs EQUAL 0)
  message(FATAL_ERROR "loop allocations: ${allocs}")
endif()

# --baseline: ddsperf brackets the pairs (before, after), cyclictest, the target ratios.
run_bench(" --baseline" ${OUT}.baseline.json --duration 1 --pairs cyclonedds_cyclonedds --no-rt
          --quiet --baseline)
require_keys("--baseline: " "${j}" "baseline\;ddsperf_rtt_us\;p50"
    "baseline\;ddsperf_rtt_us\;before\;p50" "baseline\;ddsperf_rtt_us\;after\;p50"
    "baseline\;cyclictest_us\;over_1ms" "ratio_p50" "ratio_p99")

# --vr-server: vr_server answers both users' poses; the contact round trip is reported.
run_bench(" --vr-server" ${OUT}.vr.json --duration 1 --pairs cyclonedds_cyclonedds --no-rt
          --quiet --vr-server)
require_keys("--vr-server: " "${j}" "contact_latency_us\;p99" "${p}\;contact_latency_us\;p50"
    "${p}\;vr_server\;query_us\;p99")
message(STATUS "latency_bench smoke: all keys present")
