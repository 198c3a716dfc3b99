find_package(GTest REQUIRED)
include(GoogleTest)

# Every public header compiles on its own: one translation unit per header, built as part of
# the default build (a header that misses an include breaks the build, not a test).
# (.ci/run turns it off in its sanitizer pass: the Release pass has compiled every header.)
option(ETOPT_HEADER_CHECK "Compile every public header on its own (etopt_header_check)" ON)
if(ETOPT_HEADER_CHECK)
  file(GLOB ETOPT_PUBLIC_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/include
       ${PROJECT_SOURCE_DIR}/include/etopt/*.hpp ${PROJECT_SOURCE_DIR}/include/etopt/detail/*.hpp)
  # Not the umbrella, which only includes the others (each checked here): the package_* tests
  # build examples/embedding/main.cpp, which includes it after <cstdio> only (19 s saved).
  list(REMOVE_ITEM ETOPT_PUBLIC_HEADERS etopt/etopt.hpp)
  set(header_sources)
  foreach(header IN LISTS ETOPT_PUBLIC_HEADERS)
    string(MAKE_C_IDENTIFIER ${header} id)
    set(src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
    file(CONFIGURE OUTPUT ${src} CONTENT "#include \"${header}\"\n#include \"${header}\"\n")
    list(APPEND header_sources ${src})
  endforeach()
  add_library(etopt_header_check OBJECT ${header_sources})
  target_link_libraries(etopt_header_check PRIVATE etopt::etopt etopt_warnings)
  target_compile_options(etopt_header_check PRIVATE -Werror -O0)
endif()

# Every unit test (tests/*_test.cpp) in one program, etopt_tests, compiled by default as one
# translation unit: most of a test file's compile time is the library's templates (the Driver
# for two plant kinds and several observers, Eigen, Boost.Odeint), instantiated and optimised
# once per translation unit, so one unit instead of 17 halves the whole build (Release: 338 s
# -> ~100 s of compile CPU for the tests; docs/reliability.md). ETOPT_UNITY_TESTS=OFF compiles
# each file on its own (the same program and tests): quicker rebuilds while editing one test.
# The test files share no names at namespace scope (helpers used by several go to
# test_util.hpp), so both ways compile.
# ETOPT_TEST_FILES (a list of file names here) builds the program from some of them only: the
# ThreadSanitizer pass of .ci/run takes the two whose tests start threads.
option(ETOPT_UNITY_TESTS "Compile the unit tests as one translation unit" ON)
set(ETOPT_TEST_FILES "" CACHE STRING "Unit test files to build into etopt_tests (default: all)")
if(ETOPT_TEST_FILES)
  set(ETOPT_TEST_SOURCES ${ETOPT_TEST_FILES})
else()
  file(GLOB ETOPT_TEST_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
       ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
endif()
add_executable(etopt_tests ${ETOPT_TEST_SOURCES} test_util.cpp)
target_link_libraries(etopt_tests PRIVATE etopt::etopt etopt_warnings GTest::gtest_main)
target_compile_options(etopt_tests PRIVATE -Werror)
target_include_directories(etopt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(etopt_tests PROPERTIES UNITY_BUILD ${ETOPT_UNITY_TESTS}
                      UNITY_BUILD_BATCH_SIZE 0)
# The independent truth of test_util.hpp (dense KKT solve, slowest mode of the flow, random
# problems, eigenvalues: Eigen's dense decompositions) stays a translation unit of its own,
# compiled beside the unit (one core each).
set_source_files_properties(test_util.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
gtest_discover_tests(etopt_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# The packaging itself: install to a scratch prefix, then configure, build and run the
# examples/embedding consumer against it with find_package(etopt).
set(pkg_prefix ${CMAKE_CURRENT_BINARY_DIR}/package_test/prefix)
set(pkg_build ${CMAKE_CURRENT_BINARY_DIR}/package_test/build)
add_test(NAME package_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${pkg_prefix})
add_test(NAME package_consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}/examples/embedding -B ${pkg_build}
          -DCMAKE_PREFIX_PATH=${pkg_prefix} -DCMAKE_BUILD_TYPE=Release
          -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
add_test(NAME package_consumer_build COMMAND ${CMAKE_COMMAND} --build ${pkg_build})
add_test(NAME package_consumer_run COMMAND ${pkg_build}/embedding_example)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP pkg_installed LABELS package)
set_tests_properties(package_consumer_configure PROPERTIES FIXTURES_REQUIRED pkg_installed
                     FIXTURES_SETUP pkg_configured LABELS package)
set_tests_properties(package_consumer_build PROPERTIES FIXTURES_REQUIRED pkg_configured
                     FIXTURES_SETUP pkg_built LABELS package)
set_tests_properties(package_consumer_run PROPERTIES FIXTURES_REQUIRED pkg_built LABELS package
                     PASS_REGULAR_EXPRESSION "converged: yes")

# The Python tools (plotting, example generators), when Debian's python3 with matplotlib is
# there (tools/install-deps.sh installs it).
find_program(ETOPT_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(ETOPT_SYSTEM_PYTHON)
  execute_process(COMMAND ${ETOPT_SYSTEM_PYTHON} -c "import matplotlib, numpy"
                  RESULT_VARIABLE etopt_no_matplotlib OUTPUT_QUIET ERROR_QUIET)
  if(etopt_no_matplotlib EQUAL 0)
    add_test(NAME tools_python
             COMMAND ${ETOPT_SYSTEM_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/tools/tests -v)
    set_tests_properties(tools_python PROPERTIES LABELS tools)
  else()
    message(STATUS "python3-matplotlib not found: the tools tests are skipped")
  endif()
endif()
if(ETOPT_BUILD_APPS)
  add_subdirectory(app)
endif()
if(ETOPT_BUILD_APPS)
  add_subdirectory(examples)
endif()
