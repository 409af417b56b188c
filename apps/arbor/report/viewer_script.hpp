#pragma once
// The viewer's own JavaScript (runs after three.js and OrbitControls, reads window.ARBOR_VIEWER).
namespace arbor::report {

/// Plain ES5, so that it runs wherever three.js r111 does.
extern const char* const kViewerScript;

}  // namespace arbor::report
