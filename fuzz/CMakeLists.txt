# fuzz/: the libFuzzer target over etopt_sim's input path, and its regression test.
#   fuzz_replay   fuzz_input.cpp without libFuzzer + replay_main.cpp; ctest fuzz_regressions
#                 feeds it fuzz/regressions/ (every crash input found so far) and the seeds
#   etopt_fuzz    the libFuzzer binary (ETOPT_BUILD_FUZZ=ON, clang only); see fuzz/README.md
# The seed corpus is made at configure time from examples/ and tests/app/ (each seed is the
# config, "#%network", the network file, "#%problem", the problem file; see fuzz_input.cpp).

set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds)
file(REMOVE_RECURSE ${seed_dir})
file(MAKE_DIRECTORY ${seed_dir})
file(GLOB seed_configs
  ${PROJECT_SOURCE_DIR}/examples/*/config*.yaml
  ${PROJECT_SOURCE_DIR}/tests/app/ex1/config.yaml
  ${PROJECT_SOURCE_DIR}/tests/app/smooth/config.yaml)
foreach(cfg IN LISTS seed_configs)
  get_filename_component(dir ${cfg} DIRECTORY)
  get_filename_component(dir_name ${dir} NAME)
  get_filename_component(cfg_name ${cfg} NAME_WE)
  file(READ ${cfg} text)
  set(seed "${text}")
  foreach(part network problem)
    set(${part}_text "")
    if(EXISTS ${dir}/${part}.yaml)
      file(READ ${dir}/${part}.yaml ${part}_text)
    endif()
  endforeach()
  file(WRITE ${seed_dir}/${dir_name}_${cfg_name}.yaml
       "${seed}\n#%network\n${network_text}\n#%problem\n${problem_text}")
endforeach()
file(GLOB bad_inputs ${PROJECT_SOURCE_DIR}/tests/app/bad/*.yaml)
foreach(f IN LISTS bad_inputs)
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${seed_dir}/bad_${name} COPYONLY)
endforeach()

add_executable(fuzz_replay fuzz_input.cpp replay_main.cpp)
target_link_libraries(fuzz_replay PRIVATE etopt_sim_core etopt_warnings)
if(ETOPT_BUILD_TESTS)
  add_test(NAME fuzz_regressions
           COMMAND fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions ${seed_dir})
  set_tests_properties(fuzz_regressions PROPERTIES LABELS "app;fuzz" TIMEOUT 300
                       ENVIRONMENT "ETOPT_FUZZ_OUT=${CMAKE_CURRENT_BINARY_DIR}")
endif()

if(ETOPT_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ETOPT_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(etopt_fuzz fuzz_input.cpp)
  target_link_libraries(etopt_fuzz PRIVATE etopt_sim_core etopt_warnings)
  target_compile_options(etopt_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(etopt_fuzz PRIVATE -fsanitize=fuzzer)
endif()
