# The paper's examples end to end (issue 4): every example config runs through the built
# etopt_sim (outputs in the build tree, --quiet) and example_check compares its summary.json
# with the KKT optimum.  Bounds are about 2-3x the measured values (docs/figures/runs.txt),
# so they catch a real regression, not the last digits.  The whole group takes a few seconds.
find_package(nlohmann_json 3.2 REQUIRED)

add_executable(example_check example_check.cpp)
target_link_libraries(example_check PRIVATE etopt_warnings nlohmann_json::nlohmann_json)
target_compile_features(example_check PRIVATE cxx_std_17)
target_compile_options(example_check PRIVATE -Werror)
add_dependencies(example_check etopt_sim)

set(ex_root ${PROJECT_SOURCE_DIR}/examples)
set(ex_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# etopt_example(<name> <config> [CHECKS ...] [SET key=value ...]): run <config> (relative to
# examples/) into out/<name>/ and check it.
function(etopt_example name config)
  cmake_parse_arguments(ARG "" "" "CHECKS;SET" ${ARGN})
  set(sets)
  foreach(s IN LISTS ARG_SET)
    list(APPEND sets --set ${s})
  endforeach()
  add_test(NAME example_${name}
    COMMAND example_check --summary ${ex_out}/${name}/summary.json ${ARG_CHECKS}
            -- $<TARGET_FILE:etopt_sim> ${ex_root}/${config} --out ${ex_out}/${name} --quiet ${sets})
  set_tests_properties(example_${name} PROPERTIES LABELS examples TIMEOUT 60)
  add_test(NAME example_${name}_validate COMMAND $<TARGET_FILE:etopt_sim> --validate ${ex_root}/${config} ${sets})
  set_tests_properties(example_${name}_validate PROPERTIES LABELS examples TIMEOUT 30)
endfunction()

# ---- Example 1 (resource allocation): measured max |x - x*| = 3.0e-5 at t_end 20 (seeds 1, 2),
# 2.1e-5 continuous, 3.0e-5 heterogeneous gamma, 5.5e-5 mixed rule.
etopt_example(resource_allocation resource_allocation/config.yaml CHECKS
  --max-y 1e-4 --max-x 1e-4 --optimum x11=0.7,x12=0.3,x21=0.3,x22=0.7
  # one gamma for all agents = periodic sampling: 550 broadcasts each (init + every gamma), no sync
  --equal-broadcasts --broadcasts-total 4400 --min-sync 0)
etopt_example(resource_allocation_seed2 resource_allocation/config_seed2.yaml CHECKS
  --max-y 1e-4 --max-x 1e-4 --equal-broadcasts)
etopt_example(resource_allocation_continuous resource_allocation/config_continuous.yaml CHECKS
  --max-y 1e-4 --max-x 1e-4 --broadcasts-total 8)
etopt_example(resource_allocation_heterogeneous resource_allocation/config_heterogeneous.yaml
  CHECKS --max-y 1e-4 --max-x 1e-4 --min-sync 1000)   # measured: 10435 sync broadcasts
etopt_example(resource_allocation_mixed resource_allocation/config_mixed.yaml CHECKS
  --max-y 2e-4 --max-x 2e-4)
# The paper's own scale (cost_scale 1, M_hi = 40) with gamma auto: gamma (M_hi + 1) = 3.6 > 2,
# the sampled dynamics diverge and etopt_sim stops with exit 3 (docs/paper-reproduction.md).
etopt_example(resource_allocation_cost_scale_1 resource_allocation/config.yaml
  SET simulation.cost_scale=1
  CHECKS --expect-exit 3 --expect-warning "stability: gamma x (M_hi + 1)" --expect-stderr "diverges")
set_tests_properties(example_resource_allocation_cost_scale_1_validate PROPERTIES
  PASS_REGULAR_EXPRESSION "admissible gamma bound")

# ---- Example 2 (59 generators): measured max |P - P*| before the changes at 20, 30, 40 s and at
# t_end 50: augmented 11.9, 0.737, 21.6, 0.585 MW; regular 7.14, 0.612, 16.3, 0.344 MW; static
# (no changes, t_end 40) 0.0073 MW.  The optimum must equal the generator's numpy KKT solve.
etopt_example(economic_dispatch_118 economic_dispatch_118/config.yaml CHECKS
  --scenario-max 25,1.5,40 --max-x 1.2 --max-y 1.2
  --optimum-csv ${ex_root}/economic_dispatch_118/kkt_optimum.csv after_disconnect)
etopt_example(economic_dispatch_118_regular economic_dispatch_118/config_regular.yaml CHECKS
  --scenario-max 15,1.2,30 --max-x 0.7 --max-y 0.7
  --optimum-csv ${ex_root}/economic_dispatch_118/kkt_optimum.csv after_disconnect)
etopt_example(economic_dispatch_118_static economic_dispatch_118/config_static.yaml CHECKS
  --max-x 0.02 --max-y 0.02 --equal-broadcasts
  --optimum-csv ${ex_root}/economic_dispatch_118/kkt_optimum.csv initial)

# ---- IIT 54-unit system: measured 0.0281 MW (augmented), 0.00615 MW (regular) at t_end 30.
etopt_example(economic_dispatch_iit54 economic_dispatch_iit54/config.yaml CHECKS
  --max-x 0.06 --max-y 0.06
  --optimum-csv ${ex_root}/economic_dispatch_iit54/kkt_optimum.csv p_star_mw)
etopt_example(economic_dispatch_iit54_regular economic_dispatch_iit54/config_regular.yaml CHECKS
  --max-x 0.015 --max-y 0.015
  --optimum-csv ${ex_root}/economic_dispatch_iit54/kkt_optimum.csv p_star_mw)

set_tests_properties(example_resource_allocation example_resource_allocation_continuous
  PROPERTIES FIXTURES_SETUP example1_outputs)

# ---- tools/etopt-plot on real outputs (Example 1, event-triggered and continuous), when the
# system python has matplotlib.
find_program(ETOPT_EXAMPLES_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(ETOPT_EXAMPLES_PYTHON)
  execute_process(COMMAND ${ETOPT_EXAMPLES_PYTHON} -c "import matplotlib, numpy"
                  RESULT_VARIABLE etopt_examples_no_mpl OUTPUT_QUIET ERROR_QUIET)
  if(etopt_examples_no_mpl EQUAL 0)
    add_test(NAME example_plot
      COMMAND ${CMAKE_COMMAND} -DPYTHON=${ETOPT_EXAMPLES_PYTHON}
              -DPLOT=${PROJECT_SOURCE_DIR}/tools/etopt-plot
              -DRUNS=${ex_out}/resource_allocation|${ex_out}/resource_allocation_continuous
              -DOUT=${ex_out}/plots
              -P ${CMAKE_CURRENT_SOURCE_DIR}/plot_check.cmake)
    set_tests_properties(example_plot PROPERTIES LABELS "examples;tools" TIMEOUT 120
                         FIXTURES_REQUIRED example1_outputs)
  else()
    message(STATUS "python3-matplotlib not found: example_plot is skipped")
  endif()
endif()
