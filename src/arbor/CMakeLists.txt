arbor_module(core DEPS Eigen3::Eigen)
arbor_module(sim DEPS arbor::core PRIVATE_DEPS TBB::tbb)
arbor_module(frontend DEPS arbor::core PRIVATE_DEPS TBB::tbb)
arbor_module(backend DEPS arbor::core PRIVATE_DEPS Ceres::ceres)
arbor_module(io DEPS arbor::core arbor::sim arbor::frontend arbor::backend arbor::loop PRIVATE_DEPS yaml-cpp PkgConfig::GEOGRAPHICLIB PNG::PNG
             nlohmann_json::nlohmann_json fmt::fmt liblzf::embed)
get_target_property(_lzf_sources liblzf::embed INTERFACE_SOURCES)
set_source_files_properties(${_lzf_sources} TARGET_DIRECTORY arbor_io PROPERTIES COMPILE_DEFINITIONS "INIT_HTAB=1;STRICT_ALIGN=1"
                                                                             COMPILE_OPTIONS "-w")
arbor_module(eval DEPS arbor::core PRIVATE_DEPS TBB::tbb)
arbor_module(registration DEPS arbor::core PRIVATE_DEPS TBB::tbb)
arbor_module(loop DEPS arbor::core)
if(NOT ARBOR_UNIT_TESTS_ONLY)  # its tests are end to end
  arbor_module(pipeline DEPS arbor::core arbor::frontend arbor::loop arbor::registration arbor::backend arbor::io)
endif()
arbor_module(ros2 DEPS arbor::core arbor::io PRIVATE_DEPS PkgConfig::ZSTD PkgConfig::LZ4 SQLite::SQLite3 ZLIB::ZLIB
             yaml-cpp fmt::fmt)
if(ARBOR_HAVE_ROS)
  arbor_module(ros DEPS arbor::core arbor::io arbor_ros_deps)
endif()
