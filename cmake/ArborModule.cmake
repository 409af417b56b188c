# arbor_module(NAME DEPS <targets...>): one library per folder of src/arbor/, built from every .cpp in it.
function(arbor_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT _sources)  # a module being started: headers only
    add_library(arbor_${name} INTERFACE)
    target_include_directories(arbor_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(arbor_${name} INTERFACE ${ARG_DEPS})
    add_library(arbor::${name} ALIAS arbor_${name})
    return()
  endif()
  add_library(arbor_${name} ${_sources})
  add_library(arbor::${name} ALIAS arbor_${name})
  target_include_directories(arbor_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(arbor_${name} PUBLIC ${ARG_DEPS} PRIVATE arbor_warnings ${ARG_PRIVATE_DEPS})
endfunction()

# arbor_test(MODULE DEPS <targets...>): one GoogleTest executable per folder of tests/.
function(arbor_test name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(ARBOR_UNIT_TESTS_ONLY)  # test_cli_*.cpp start `arbor`: end-to-end, not unit tests
    list(FILTER _sources EXCLUDE REGEX "/test_cli_[^/]*\\.cpp$")
  endif()
  if(NOT _sources)
    return()
  endif()
  add_executable(test_${name} ${_sources})
  # Unity build: the test files of a folder compiled a few at a time, so gtest, Eigen and the
  # module headers are parsed once per batch, not once per file (the tests are 60 % of the build).
  # File-local helpers must therefore have distinct names within a folder (shared ones live in
  # tests/support/). -DARBOR_UNITY_TESTS=OFF compiles them one by one.
  if(ARBOR_UNITY_TESTS)
    set_target_properties(test_${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} arbor_test_support GTest::gtest GTest::gtest_main
                                             arbor_warnings)
  math(EXPR _timeout "600 * ${ARBOR_TEST_TIMEOUT_SCALE}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${_timeout} LABELS ${name})
endfunction()
