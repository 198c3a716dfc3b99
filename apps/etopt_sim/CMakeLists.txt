# etopt_sim: the simulator application (YAML in, CSV / JSON out). See docs/config.md.
find_package(yaml-cpp REQUIRED)
find_package(muparser REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

add_executable(etopt_sim
  main.cpp
  config.cpp
  expression.cpp
  output.cpp
  simulate.cpp
  tree.cpp)
target_compile_features(etopt_sim PRIVATE cxx_std_17)
target_link_libraries(etopt_sim PRIVATE
  etopt::etopt etopt_warnings yaml-cpp muparser::muparser CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS etopt_sim)
