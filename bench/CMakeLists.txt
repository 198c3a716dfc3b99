# Benchmarks of issue 5 (see README.md here). Built only with -DETOPT_BUILD_BENCH=ON.
#   bench_driver           Google Benchmark cases: the Driver on W1..W4, baseline B
#   bench_run              one whole run of one workload per process (peak RSS, long rows)
#   bench_check_baseline   baseline B gives the driver's broadcast sequence
#   bench_partition_stats  W3's broadcast sequence cut into regions: what a parallel event loop
#                          would meet (border broadcasts, segments, bound on the speed-up)
#   bench_expression       etopt_sim's plant expressions (muparser) against C++ callables
#                          (only where etopt_sim is built)
# Always optimised: Release (-O3) or RelWithDebInfo as configured, else -O2 is added (a Debug
# benchmark measures nothing useful). -g unless ETOPT_BENCH_DEBUG_INFO=OFF, so that perf /
# callgrind name source lines.
find_package(benchmark REQUIRED)

set(etopt_bench_opt "")
if(NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  message(WARNING "bench/: CMAKE_BUILD_TYPE='${CMAKE_BUILD_TYPE}'; the benchmarks add -O2, but "
                  "configure -DCMAKE_BUILD_TYPE=Release for numbers worth reporting")
  set(etopt_bench_opt -O2)
endif()

# -g doubles the compile time of a benchmark program (check_baseline.cpp: 65 s against 29 s of
# CPU); .ci/run, which only runs the smoke tests, turns it off.
option(ETOPT_BENCH_DEBUG_INFO "Compile the benchmarks with -g (perf and callgrind name lines)" ON)
if(ETOPT_BENCH_DEBUG_INFO)
  list(APPEND etopt_bench_opt -g)
endif()

function(etopt_bench_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE etopt::etopt etopt_warnings)
  target_compile_options(${name} PRIVATE ${etopt_bench_opt})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

etopt_bench_executable(bench_driver bench_driver.cpp bench_nonlinear.cpp)
target_link_libraries(bench_driver PRIVATE benchmark::benchmark)
etopt_bench_executable(bench_run bench_run.cpp)
etopt_bench_executable(bench_check_baseline check_baseline.cpp)
etopt_bench_executable(bench_partition_stats partition_stats.cpp)

# ctest: every benchmark case once at a tiny size (so none rots), and B == driver.
enable_testing()
add_test(NAME bench_smoke COMMAND bench_driver --tiny --benchmark_min_time=0)
add_test(NAME bench_baseline_matches_driver COMMAND bench_check_baseline)
add_test(NAME bench_run_smoke COMMAND bench_run W3 --n 50 --physical exact)
add_test(NAME bench_run_no_checksum_smoke
         COMMAND bench_run W3 --n 50 --physical exact --threads 2 --no-checksum)
add_test(NAME bench_partition_stats_smoke COMMAND bench_partition_stats --n 60 --regions 3)
set_tests_properties(bench_smoke bench_baseline_matches_driver bench_run_smoke
                     bench_run_no_checksum_smoke bench_partition_stats_smoke
                     PROPERTIES LABELS bench TIMEOUT 300)
set_tests_properties(bench_baseline_matches_driver PROPERTIES
                     PASS_REGULAR_EXPRESSION "baseline B matches the driver")
set_tests_properties(bench_run_no_checksum_smoke PROPERTIES
                     PASS_REGULAR_EXPRESSION "broadcasts=[1-9][0-9]* .* checksum=off")

# The cost of etopt_sim's expressions, where the simulator is built (it links its core).
if(TARGET etopt_sim_core)
  etopt_bench_executable(bench_expression bench_expression.cpp)
  target_link_libraries(bench_expression PRIVATE etopt_sim_core benchmark::benchmark)
  add_test(NAME bench_expression_smoke COMMAND bench_expression --tiny --benchmark_min_time=0)
  set_tests_properties(bench_expression_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()

# app_per_kink.sh once at a tiny size, where the simulator is built too: it checks that
# bench_run --write-config gives etopt_sim the same workload (the same broadcasts).
if(TARGET etopt_sim)
  add_test(NAME bench_app_per_kink_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_per_kink.sh --bench $<TARGET_FILE:bench_run>
                   --sim $<TARGET_FILE:etopt_sim> --n 30 --t-end 0.3 --runs 1)
  set_tests_properties(bench_app_per_kink_smoke PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "broadcasts match")
  # app_threads.sh once at a tiny size: etopt_sim's outputs on 1 and 2 threads (the event
  # writer's thread included) must be the same bytes.
  add_test(NAME bench_app_threads_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app_threads.sh --bench $<TARGET_FILE:bench_run>
                   --sim $<TARGET_FILE:etopt_sim> --n 300 --t-end 0.5 --runs 1)
  set_tests_properties(bench_app_threads_smoke PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "outputs identical on 1 and 2 threads")
endif()

# cache_misses.sh once at a tiny size, and the work per broadcast at two n, where valgrind is
# installed (tools/install-deps.sh installs it for CI; the library and the simulator do not
# need it).
find_program(ETOPT_VALGRIND valgrind)
if(ETOPT_VALGRIND)
  add_test(NAME bench_cache_misses_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cache_misses.sh --bench $<TARGET_FILE:bench_run>
                   --t0 0.5 --t1 1 -- W3 --n 50 --physical exact)
  set_tests_properties(bench_cache_misses_smoke PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "ll_misses_per_broadcast=[0-9]")
  # The work per broadcast must not grow with n (issue 5): W3's instructions per broadcast at
  # n = 3000 within 1.5x of those at n = 100 (1.09x now; an O(n) loop per broadcast gives ~9x).
  add_test(NAME bench_work_per_broadcast_flat_in_n
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/work_scaling.sh --bench $<TARGET_FILE:bench_run>
                   --sizes "100 3000" --t0 0.2 --t1 0.4 --max-ratio 1.5 -- W3 --physical off)
  set_tests_properties(bench_work_per_broadcast_flat_in_n PROPERTIES LABELS bench TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "verdict=within")
endif()
