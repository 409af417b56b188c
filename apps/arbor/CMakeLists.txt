file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(arbor ${_sources})
target_link_libraries(arbor PRIVATE arbor::io arbor::eval arbor::sim arbor::frontend arbor::loop arbor::registration arbor::pipeline TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                                    arbor_warnings)
