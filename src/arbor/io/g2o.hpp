#pragma once
// g2o pose graphs (the text format of g2o and of the public SLAM benchmark graphs), 3D only:
//
//     VERTEX_SE3:QUAT id x y z qx qy qz qw
//     EDGE_SE3:QUAT from to x y z qx qy qz qw I11 I12 .. I16 I22 .. I26 .. I66   (upper triangle, row-major)
//     FIX id [id ...]
//
// The information is in g2o's order, translation then rotation, which is backend::PoseEdge's
// convention. Lines starting with '#' are comments; blank lines are skipped.
#include <filesystem>

#include "arbor/backend/pose_graph.hpp"

namespace arbor::io {

/// Reads a g2o file. Vertices, edges and FIX lines may come in any order. Quaternions are
/// normalised. An edge between consecutive ids (to == from + 1) is Odometry, any other is Loop.
/// Throws FileError when the file cannot be read; FormatError (file, line, what was expected) for an
/// unknown tag, a wrong number of fields, a token that is not a finite number or id, a zero
/// quaternion, a duplicate vertex, an edge or FIX naming a missing vertex, an invalid information
/// matrix, or a file without vertices.
backend::PoseGraph read_g2o(const std::filesystem::path& file);

/// Writes `graph` in the same format (vertices, then edges, then one FIX line for the fixed nodes),
/// every number in its shortest exact decimal form, so read_g2o gives back the same graph (rotations
/// to within the round-off of the matrix <-> quaternion conversion, ~1e-16). The text
/// goes to a temporary file beside `file` which is then renamed over it, so `file` is never left half
/// written. Throws FileError when the temporary file cannot be written or renamed.
void write_g2o(const std::filesystem::path& file, const backend::PoseGraph& graph);

}  // namespace arbor::io
