file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The HTML report (apps/arbor/report/): a library of its own so that tests/report can link it.
# three.js is read when a report is written; ARBOR_THREE_JS_DIR says where (libjs-three's path).
set(ARBOR_THREE_JS_DIR "/usr/share/javascript/three" CACHE PATH "three.js r111 (three.min.js, examples/js/controls)")
file(GLOB _report_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp)
add_library(arbor_report STATIC ${_report_sources})
target_include_directories(arbor_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(arbor_report PRIVATE ARBOR_THREE_JS_DIR="${ARBOR_THREE_JS_DIR}")
target_link_libraries(arbor_report PUBLIC arbor::io arbor::eval nlohmann_json::nlohmann_json PRIVATE fmt::fmt
                                                                                               arbor_warnings)

add_executable(arbor ${_sources})
target_link_libraries(arbor PRIVATE arbor_report arbor::io arbor::eval arbor::sim arbor::frontend arbor::loop arbor::registration arbor::pipeline TBB::tbb CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                                    arbor_warnings)
target_compile_definitions(arbor PRIVATE ARBOR_VERSION_STRING="${PROJECT_VERSION}")
