# The ROS1 node (`arbor_node`) and its integration test. Built only when the top-level CMakeLists
# found ROS (ARBOR_HAVE_ROS); the bag and PointCloud2 code it uses lives in src/arbor/ros/.
add_library(arbor_ros_node STATIC src/slam_node.cpp src/node_messages.cpp src/node_params.cpp)
target_include_directories(arbor_ros_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(arbor_ros_node PUBLIC arbor::ros arbor::pipeline arbor::io arbor_ros_node_deps
                                     PRIVATE arbor_warnings)

add_executable(arbor_node src/main.cpp)
target_link_libraries(arbor_node PRIVATE arbor_ros_node arbor_warnings)

if(ARBOR_BUILD_TESTS)
  add_executable(test_ros_node test/test_node_integration.cpp)
  target_link_libraries(test_ros_node PRIVATE arbor_ros_node arbor::eval arbor_test_support nlohmann_json::nlohmann_json GTest::gtest_main
                                              arbor_warnings)
  target_compile_definitions(test_ros_node PRIVATE ARBOR_NODE_BINARY="$<TARGET_FILE:arbor_node>")
  add_dependencies(test_ros_node arbor_node arbor)
  add_test(NAME ros_node_integration COMMAND test_ros_node)
  math(EXPR _timeout "300 * ${ARBOR_TEST_TIMEOUT_SCALE}")
  set_tests_properties(ros_node_integration PROPERTIES TIMEOUT ${_timeout} RUN_SERIAL TRUE LABELS ros_node)
endif()
