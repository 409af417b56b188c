# libFuzzer targets, one per reader (ARBOR_FUZZ=ON; configure and run them with scripts/fuzz.sh,
# which builds the whole tree with -fsanitize=fuzzer-no-link,address,undefined).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ARBOR_FUZZ=ON needs clang++ (libFuzzer); use scripts/fuzz.sh")
endif()

add_library(arbor_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(arbor_fuzz_support PUBLIC arbor::io PRIVATE arbor_warnings)

set(_arbor_fuzz_readers kitti_bin pcd ply kitti_trajectory tum_trajectory times kitti_calib g2o gnss_csv nmea
                        frontend_yaml scene_yaml sensor_yaml)
if(ARBOR_HAVE_ROS)
  list(APPEND _arbor_fuzz_readers bag)
endif()

add_custom_target(fuzz_all)
foreach(_reader IN LISTS _arbor_fuzz_readers)
  add_executable(fuzz_${_reader} fuzz_${_reader}.cpp)
  target_link_libraries(fuzz_${_reader} PRIVATE arbor_fuzz_support arbor_warnings)
  target_link_options(fuzz_${_reader} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all fuzz_${_reader})
endforeach()
if(ARBOR_HAVE_ROS)
  target_link_libraries(fuzz_bag PRIVATE arbor::ros)
endif()

# Writes fuzz/corpus/ (scripts/fuzz.sh --seeds); a plain program, not a fuzzer.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE arbor::io arbor_warnings)
if(ARBOR_HAVE_ROS)
  target_link_libraries(fuzz_make_seeds PRIVATE arbor::ros)
endif()
add_dependencies(fuzz_all fuzz_make_seeds)

# The list scripts/fuzz.sh runs (the bag target exists only with ROS).
string(REPLACE ";" "\n" _arbor_fuzz_list "${_arbor_fuzz_readers}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.txt "${_arbor_fuzz_list}\n")
