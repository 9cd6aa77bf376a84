// Reading pose graphs from g2o and TORO files.
//
// Supported lines (one record per line; fields separated by blanks or tabs):
//
//   g2o, 2D   VERTEX_SE2 id x y theta
//             EDGE_SE2 i j x y theta I11 I12 I13 I22 I23 I33
//   g2o, 3D   VERTEX_SE3:QUAT id x y z qx qy qz qw
//             EDGE_SE3:QUAT i j x y z qx qy qz qw I11 I12 .. I16 I22 .. I66
//   g2o       FIX id [id ...]
//   g2o, 2D   EDGE_SE2_PRIOR id x y theta I11 I12 I13 I22 I23 I33
//   g2o, 3D   EDGE_SE3_PRIOR id offset_id x y z qx qy qz qw I11 .. I66
//             PARAMS_SE3OFFSET offset_id x y z qx qy qz qw
//   TORO, 2D  VERTEX2 id x y theta
//             EDGE2 i j dx dy dtheta Ixx Ixy Iyy Itt Ixt Iyt
//   TORO, 3D  VERTEX3 id x y z roll pitch yaw
//             EDGE3 i j x y z roll pitch yaw I11 I12 .. I16 I22 .. I66
//
// An edge measures Z = T_i^-1 T_j, a prior Z = T_id (types.h); a 3D prior
// must refer to an identity PARAMS_SE3OFFSET (the only offset supported). The g2o information matrices are
// the upper triangle, row-major, in the order (translation, rotation) — the
// order of types.h. TORO's 2D information comes in its own order (xx, xy, yy,
// theta-theta, x-theta, y-theta) and is rearranged. TORO's Euler angles are
// Z-Y-X: R = Rz(yaw) Ry(pitch) Rx(roll). TORO's 3D information over
// (roll, pitch, yaw) is taken as information over the rotation vector: the two
// agree to first order near the identity, which is where the measurement
// noise lives.
//
// Format (g2o and TORO may be mixed) and dimension are detected from the tags.
// Blank lines, comments ('#' to the end of the line), CRLF line endings,
// trailing blanks and a UTF-8 byte order mark are accepted. Lines with an
// unknown tag are skipped; one LOG(WARNING) at the end counts them and names
// the first, and those whose tag starts with EDGE_ (constraints the solve
// will not see, e.g. EDGE_SE3_XYZ) are counted per tag in
// skipped_constraint_lines, for the tools' reports.
//
// Rejected, with "FILE:LINE: reason" (or "FILE: reason" for the whole file):
// too few or too many fields, a field that is not a number (the whole token
// must parse: "1.0abc" is an error), NaN or Inf, a negative or non-integer id,
// a quaternion that cannot be normalized (norm < 1e-6), an information matrix
// that is not positive definite, a self-loop (i == j), duplicate vertex ids,
// an edge to a vertex that has no VERTEX line (when the file has VERTEX lines),
// a FIX of an unknown id, a prior on an unknown vertex (no VERTEX line, or on
// no edge when the file has no VERTEX lines), an EDGE_SE3_PRIOR whose offset
// id no PARAMS_SE3OFFSET line defines or whose offset is not the identity, a
// duplicate PARAMS_SE3OFFSET id, 2D and 3D records in one file, a file with
// no edges, and a file that cannot be read. Connectivity is not checked here (see
// spanning_tree.h).
//
// Quaternions are normalized. Constraints keep file order, including reversed
// (i > j) and parallel edges; constraint_lines[k] is the 1-based line of
// constraint k. Vertex ids need be neither contiguous nor sorted.

#ifndef CBPGO_IO_POSE_GRAPH_READER_H_
#define CBPGO_IO_POSE_GRAPH_READER_H_

#include <string>
#include <utility>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

struct PoseGraph2d {
  // The VERTEX lines' poses; empty when the file has none (has_vertices is
  // then false and initial poses must be composed, see spanning_tree.h).
  MapOfPoses2d poses;
  VectorOfConstraints2d constraints;  // file order
  bool has_vertices = false;
  std::vector<int> fixed_ids;         // FIX ids, file order, no duplicates
  std::vector<int> constraint_lines;  // 1-based, one per constraint
  VectorOfPosePriors2d priors;        // file order
  std::vector<int> prior_lines;       // 1-based, one per prior
  // Skipped lines with an unknown EDGE_* tag: (tag, count), first seen first.
  std::vector<std::pair<std::string, int>> skipped_constraint_lines;
};

struct PoseGraph3d {
  MapOfPoses poses;  // as PoseGraph2d::poses
  VectorOfConstraints constraints;
  bool has_vertices = false;
  std::vector<int> fixed_ids;
  std::vector<int> constraint_lines;
  VectorOfPosePriors priors;
  std::vector<int> prior_lines;
  std::vector<std::pair<std::string, int>> skipped_constraint_lines;
};

struct PoseGraphFile {
  int dimension = 0;  // 2 or 3; only the matching graph is filled
  PoseGraph2d graph2d;
  PoseGraph3d graph3d;
};

// Reads a 2D or 3D pose graph. Returns false with *error = "FILE:LINE: reason"
// (or "FILE: reason") on bad input; *file is then reset to its default (empty)
// state, never a partial graph.
bool ReadPoseGraphFile(const std::string& filename, PoseGraphFile* file,
                       std::string* error);

// As ReadPoseGraphFile, from the bytes of a file already in memory; `name`
// stands for the file in messages ("NAME:LINE: reason"). ReadPoseGraphFile
// reads the file and calls this, so both accept exactly the same inputs (the
// fuzz targets of fuzz/ call it directly). Any bytes are valid input: the
// result is a graph or an error, never a crash.
bool ReadPoseGraphFromString(const std::string& contents,
                             const std::string& name, PoseGraphFile* file,
                             std::string* error);

// As ReadPoseGraphFile, but a file of the other dimension is an error.
bool ReadPoseGraph2d(const std::string& filename, PoseGraph2d* graph,
                     std::string* error);
bool ReadPoseGraph3d(const std::string& filename, PoseGraph3d* graph,
                     std::string* error);

// Reads the format of the Ceres pose-graph examples that WritePoses writes:
// one pose per line, "id x y yaw_radians" (2D) or "id x y z q_x q_y q_z q_w"
// (3D); blank lines and comments allowed, quaternions normalized. Rejected as
// in ReadPoseGraphFile: a wrong number of fields, a field that is not a
// number, NaN/Inf, a bad id or quaternion, a duplicate id, no poses, an
// unreadable file. On failure *poses is empty.
bool ReadPoses(const std::string& filename, MapOfPoses* poses,
               std::string* error);
bool ReadPoses(const std::string& filename, MapOfPoses2d* poses,
               std::string* error);
// As ReadPoses, from the bytes of a file already in memory (see
// ReadPoseGraphFromString).
bool ReadPosesFromString(const std::string& contents, const std::string& name,
                         MapOfPoses* poses, std::string* error);
bool ReadPosesFromString(const std::string& contents, const std::string& name,
                         MapOfPoses2d* poses, std::string* error);

// (id_begin, id_end) of each constraint of the file's graph, in file order
// (the edge indices of the MCB tools); empty for an empty file.
std::vector<std::pair<int, int>> EdgeEndpoints(const PoseGraphFile& file);

// The quaternion of Z-Y-X Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll), as
// used by TORO's VERTEX3/EDGE3.
Eigen::Quaterniond QuaternionFromRollPitchYaw(double roll, double pitch,
                                              double yaw);

}  // namespace cbpgo

#endif  // CBPGO_IO_POSE_GRAPH_READER_H_
