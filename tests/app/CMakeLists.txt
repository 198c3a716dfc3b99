# End-to-end tests of etopt_sim: app_sim_test spawns the built binary on the configs in this
# folder (ex1/: the paper's Example 1; bad/: one invalid input per file, expectations inside).
find_package(nlohmann_json 3.2 REQUIRED)

# app_reliability_test: faults (numerical failures, limits, signals, write errors, determinism;
# fault/ holds its configs). app_core_test: etopt_sim_core in-process (limits, estimates).
foreach(name app_sim_test app_reliability_test)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE etopt_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_compile_options(${name} PRIVATE -Werror)
  target_compile_definitions(${name} PRIVATE
    ETOPT_SIM_EXE="$<TARGET_FILE:etopt_sim>"
    ETOPT_APP_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    ETOPT_APP_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
  add_dependencies(${name} etopt_sim)
  # PRE_TEST: the test list is read when ctest runs, so a new file in bad/ (one test case
  # each, found at run time) is a test without relinking.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS app TIMEOUT 300)
endforeach()

add_executable(app_core_test app_core_test.cpp)
target_link_libraries(app_core_test PRIVATE etopt_sim_core etopt_warnings GTest::gtest_main)
target_compile_options(app_core_test PRIVATE -Werror)
target_compile_definitions(app_core_test PRIVATE ETOPT_APP_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(app_core_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS app)
