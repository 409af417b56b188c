# The benchmarks are built on demand (`make bench`, target bench_all), not by `make test`, whose
# time budget they would spend on code no test runs.
file(GLOB _bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_custom_target(bench_all)
foreach(src ${_bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  add_dependencies(bench_all ${name})
  target_link_libraries(${name} PRIVATE arbor::io arbor::eval arbor::sim arbor::frontend arbor::registration arbor::loop arbor::pipeline
                                        benchmark::benchmark arbor_warnings)
  target_compile_definitions(${name} PRIVATE ARBOR_DATA_DIR="${ARBOR_DATA_DIR}")
endforeach()

# PCL is the peer of the registration benchmark and of nothing else: it is looked for here, so its
# variables and imported targets stay in this directory, and only bench_registration links it. Its
# headers are SYSTEM includes, so our warning flags (and -Werror) do not fire inside them. Without
# PCL the benchmark builds with our rows only.
if(TARGET bench_registration)
  target_link_libraries(bench_registration PRIVATE TBB::tbb)
  find_package(PCL QUIET COMPONENTS common kdtree search registration)
  if(PCL_FOUND)
    # Only the -D entries: old PCL configs put -march=native and SSE flags in PCL_DEFINITIONS, which
    # would build this target for another CPU than our libraries (and change Eigen's alignment).
    # Newer ones put such flags in PCL_COMPILE_OPTIONS on their imported targets; Debian's is empty.
    if(PCL_COMPILE_OPTIONS)
      message(WARNING "bench_registration: PCL adds compile options ${PCL_COMPILE_OPTIONS}")
    endif()
    set(_pcl_defines "")
    foreach(def ${PCL_DEFINITIONS})
      string(REPLACE " " ";" _parts "${def}")
      foreach(part ${_parts})
        if(part MATCHES "^-D")
          list(APPEND _pcl_defines "${part}")
        elseif(NOT part STREQUAL "")
          message(STATUS "bench_registration: ignoring PCL flag ${part}")
        endif()
      endforeach()
    endforeach()
    target_include_directories(bench_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(bench_registration PRIVATE ${PCL_LIBRARIES})
    target_compile_definitions(bench_registration PRIVATE ${_pcl_defines} ARBOR_HAVE_PCL=1)
    # GCC 12 reports -Warray-bounds after inlining PCL's SVD step (Eigen 3x1 loads in
    # transformation_estimation_svd.hpp) in our translation unit, where SYSTEM does not hide it.
    target_compile_options(bench_registration PRIVATE -Wno-array-bounds)
    message(STATUS "bench_registration: with PCL ${PCL_VERSION}")
  else()
    message(STATUS "bench_registration: PCL not found, our methods only")
  endif()
endif()
