# etopt_sim: the simulator application (YAML in, CSV / JSON out). See docs/config.md.
# etopt_sim_core holds everything but the command line, so that the fuzz target (fuzz/) and the
# tests can drive the same input path as the binary.
find_package(yaml-cpp REQUIRED)
find_package(muparser REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

add_library(etopt_sim_core STATIC
  config.cpp
  expression.cpp
  limits.cpp
  output.cpp
  simulate.cpp
  tree.cpp)
target_compile_features(etopt_sim_core PUBLIC cxx_std_17)
target_include_directories(etopt_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(etopt_sim_core
  PUBLIC etopt::etopt yaml-cpp muparser::muparser nlohmann_json::nlohmann_json
  PRIVATE etopt_warnings)

add_executable(etopt_sim main.cpp)
target_link_libraries(etopt_sim PRIVATE etopt_sim_core etopt_warnings CLI11::CLI11)
install(TARGETS etopt_sim)
