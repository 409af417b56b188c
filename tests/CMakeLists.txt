add_library(arbor_test_support INTERFACE)
target_include_directories(arbor_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(arbor_test_support INTERFACE ARBOR_DATA_DIR="${ARBOR_DATA_DIR}"
                                                        ARBOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET arbor)
  target_compile_definitions(arbor_test_support INTERFACE ARBOR_BINARY="$<TARGET_FILE:arbor>")
endif()

arbor_test(core DEPS arbor::core)
arbor_test(io DEPS arbor::io)
arbor_test(frontend DEPS arbor::frontend arbor::io arbor::sim arbor::eval TBB::tbb)
arbor_test(sim DEPS arbor::sim arbor::io TBB::tbb)
arbor_test(eval DEPS arbor::eval arbor::io)
arbor_test(loop DEPS arbor::loop)
arbor_test(backend DEPS arbor::backend arbor::io)
arbor_test(registration DEPS arbor::registration arbor::io arbor::sim arbor::frontend TBB::tbb)
arbor_test(ros2 DEPS arbor::ros2 arbor::io arbor::sim)  # ROS 2 bags: real files, round trips, the CLI
if(ARBOR_HAVE_ROS)  # bag input: decoding, round trips, and the CLI on bags (tests/ros/test_cli_bag.cpp)
  arbor_test(ros DEPS arbor::ros arbor::io arbor::sim)
endif()
if(NOT ARBOR_UNIT_TESTS_ONLY)  # the end-to-end suites: the pipeline, `arbor` and its report
  arbor_test(pipeline DEPS arbor::pipeline arbor::sim arbor::eval TBB::tbb)
  arbor_test(integration DEPS arbor::io arbor::eval arbor::sim nlohmann_json::nlohmann_json)
  arbor_test(report DEPS arbor_report arbor::io nlohmann_json::nlohmann_json)
  add_dependencies(test_ros2 arbor)
  if(ARBOR_HAVE_ROS)
    add_dependencies(test_ros arbor)
  endif()
endif()

# The house style is checked by the test suite itself, so CI (which runs `make test`) enforces it.
find_program(CLANG_FORMAT_PROGRAM clang-format)
if(CLANG_FORMAT_PROGRAM)
  add_test(NAME format_check
           COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${CLANG_FORMAT_PROGRAM} -DROOT=${PROJECT_SOURCE_DIR}
                   -P ${PROJECT_SOURCE_DIR}/cmake/FormatCheck.cmake)
endif()
