# ctest example_plot: tools/etopt-plot on real etopt_sim outputs; every PNG must be written.
# -DPYTHON=... -DPLOT=tools/etopt-plot -DRUNS=dir1|dir2 -DOUT=folder
string(REPLACE "|" ";" runs "${RUNS}")
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${PYTHON} ${PLOT} ${runs} --labels event-triggered continuous
                        --out ${OUT} --dpi 60
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "etopt-plot failed with ${rc}")
endif()
foreach(png states triggers intervals distance multipliers rate graph)
  set(f ${OUT}/${png}.png)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "${f} was not written")
  endif()
  file(SIZE ${f} size)
  if(size LESS 1000)
    message(FATAL_ERROR "${f} is only ${size} bytes")
  endif()
  file(READ ${f} magic LIMIT 4 HEX)
  if(NOT magic STREQUAL "89504e47")
    message(FATAL_ERROR "${f} is not a PNG (${magic})")
  endif()
endforeach()
# the sweep mode on the same two runs (their summary.json carries the effective config)
execute_process(COMMAND ${PYTHON} ${PLOT} ${runs} --sweep --sweep-key simulation.trigger.gamma
                        --out ${OUT}/sweep --dpi 60 --values 0.0364 0
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/sweep/sweep_final.png)
  message(FATAL_ERROR "etopt-plot --sweep failed with ${rc}")
endif()
