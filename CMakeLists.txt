cmake_minimum_required(VERSION 3.16)

# The single source of truth for the version: etopt/version.hpp is generated from it.
project(etopt VERSION 0.1.0 DESCRIPTION "Distributed constrained optimisation by uncertain multi-agent systems with event-triggered communication" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(ETOPT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ETOPT_BUILD_APPS "Build the etopt_sim simulator" ON)
option(ETOPT_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(ETOPT_BUILD_FUZZ "Build the libFuzzer target fuzz/etopt_fuzz (clang; see fuzz/README.md)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.66 REQUIRED)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/etopt/version.hpp @ONLY)

add_library(etopt INTERFACE)
add_library(etopt::etopt ALIAS etopt)
target_compile_features(etopt INTERFACE cxx_std_17)
target_include_directories(etopt INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(etopt INTERFACE Eigen3::Eigen Boost::headers)

# Warnings used for everything this project compiles itself (not exported to users).
add_library(etopt_warnings INTERFACE)
target_compile_options(etopt_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(ETOPT_WERROR)
  target_compile_options(etopt_warnings INTERFACE -Werror)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ---- install + package config -------------------------------------------------------------
install(TARGETS etopt EXPORT etoptTargets)
install(DIRECTORY include/etopt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/etopt/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/etopt)
set(ETOPT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/etopt)
install(EXPORT etoptTargets NAMESPACE etopt:: DESTINATION ${ETOPT_CMAKE_DIR})
configure_package_config_file(cmake/etoptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/etoptConfig.cmake INSTALL_DESTINATION ${ETOPT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/etoptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/etoptConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/etoptConfigVersion.cmake
        DESTINATION ${ETOPT_CMAKE_DIR})

if(ETOPT_BUILD_APPS)
  add_subdirectory(apps/etopt_sim)
endif()

if(ETOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ETOPT_BUILD_APPS)
  add_subdirectory(fuzz)  # the fuzz regression test; the fuzz target with ETOPT_BUILD_FUZZ
endif()

if(ETOPT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
