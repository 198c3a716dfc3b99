# End-to-end tests of etopt_sim: app_sim_test spawns the built binary on the configs in this
# folder (ex1/: the paper's Example 1; bad/: one invalid input per file, expectations inside).
find_package(nlohmann_json 3.2 REQUIRED)

add_executable(app_sim_test app_sim_test.cpp)
target_link_libraries(app_sim_test PRIVATE etopt_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_features(app_sim_test PRIVATE cxx_std_17)
target_compile_options(app_sim_test PRIVATE -Werror)
target_compile_definitions(app_sim_test PRIVATE
  ETOPT_SIM_EXE="$<TARGET_FILE:etopt_sim>"
  ETOPT_APP_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  ETOPT_APP_WORK_DIR="${CMAKE_CURRENT_BINARY_DIR}/work")
add_dependencies(app_sim_test etopt_sim)
gtest_discover_tests(app_sim_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS app TIMEOUT 120)
