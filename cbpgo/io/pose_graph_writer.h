// Writing poses and pose graphs. Every file goes through WriteFileAtomically
// (atomic_file.h): readers see the old file or the complete new one.
//
// Numbers are written with 17 significant digits (%.17g), so that reading a
// file back gives the same doubles. A non-finite value anywhere is refused:
// nothing is written and false is returned with a message naming the file and
// the offending pose or constraint.

#ifndef CBPGO_IO_POSE_GRAPH_WRITER_H_
#define CBPGO_IO_POSE_GRAPH_WRITER_H_

#include <string>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

// The format of the Ceres pose-graph examples, one pose per line in id order:
//   3D: id x y z q_x q_y q_z q_w
//   2D: id x y yaw_radians
bool WritePoses(const std::string& filename, const MapOfPoses& poses,
                std::string* error);
bool WritePoses(const std::string& filename, const MapOfPoses2d& poses,
                std::string* error);

// TUM RGB-D trajectory format (the evaluation tools' input), one pose per line
// in id order:
//   timestamp tx ty tz qx qy qz qw
// The timestamp is the vertex id (pose graphs carry no time). A 2D pose is
// written as the 3D pose (x, y, 0) rotated by yaw about z:
// q = (0, 0, sin(yaw/2), cos(yaw/2)).
bool WriteTum(const std::string& filename, const MapOfPoses& poses,
              std::string* error);
bool WriteTum(const std::string& filename, const MapOfPoses2d& poses,
              std::string* error);

// Marginal covariances (ceres_adapter/marginal_covariance.h), one pose per
// line in id order: the id, then the 6x6 (3D) or 3x3 (2D) matrix row by row,
// in the tangent order of types.h (translation first):
//   3D: id c00 c01 ... c05 c10 ... c55        2D: id c00 c01 c02 c10 ... c22
bool WriteCovariances(const std::string& filename,
                      const MapOfCovariances& covariances, std::string* error);
bool WriteCovariances(const std::string& filename,
                      const MapOfCovariances2d& covariances,
                      std::string* error);

// g2o: a VERTEX line per pose (id order), then an EDGE line per constraint
// (input order) with the upper triangle of its information matrix, row-major
// (pose_graph_reader.h reads it back; the matrix is taken as symmetric, its
// lower triangle is not written). `poses` may be empty (edges only).
bool WriteG2o(const std::string& filename, const MapOfPoses& poses,
              const VectorOfConstraints& constraints, std::string* error);
bool WriteG2o(const std::string& filename, const MapOfPoses2d& poses,
              const VectorOfConstraints2d& constraints, std::string* error);
// The same, then a FIX line of `fixed_ids` (none if empty) and a prior line
// per prior: EDGE_SE2_PRIOR, or EDGE_SE3_PRIOR with offset 0 after a
// PARAMS_SE3OFFSET 0 line of the identity offset.
bool WriteG2o(const std::string& filename, const MapOfPoses& poses,
              const VectorOfConstraints& constraints,
              const VectorOfPosePriors& priors,
              const std::vector<int>& fixed_ids, std::string* error);
bool WriteG2o(const std::string& filename, const MapOfPoses2d& poses,
              const VectorOfConstraints2d& constraints,
              const VectorOfPosePriors2d& priors,
              const std::vector<int>& fixed_ids, std::string* error);

}  // namespace cbpgo

#endif  // CBPGO_IO_POSE_GRAPH_WRITER_H_
