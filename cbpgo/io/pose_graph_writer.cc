#include "cbpgo/io/pose_graph_writer.h"

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <vector>

#include "cbpgo/io/atomic_file.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// Appends " %.17g" per value; returns false if one is not finite.
bool AppendNumbers(std::initializer_list<double> values, std::string* out) {
  char buffer[32];
  for (const double value : values) {
    if (!std::isfinite(value)) return false;
    std::snprintf(buffer, sizeof(buffer), " %.17g", value);
    out->append(buffer);
  }
  return true;
}

template <int N>
bool AppendUpperTriangle(const Eigen::Matrix<double, N, N>& information,
                         std::string* out) {
  for (int r = 0; r < N; ++r) {
    for (int c = r; c < N; ++c) {
      if (!AppendNumbers({information(r, c)}, out)) return false;
    }
  }
  return true;
}

bool AppendPoseNumbers(const Pose3d& pose, std::string* out) {
  return AppendNumbers({pose.p.x(), pose.p.y(), pose.p.z(), pose.q.x(),
                        pose.q.y(), pose.q.z(), pose.q.w()},
                       out);
}

bool AppendPoseNumbers(const Pose2d& pose, std::string* out) {
  return AppendNumbers({pose.x, pose.y, pose.yaw_radians}, out);
}

template <typename Pose>
bool AppendPose(int id, const Pose& pose, std::string* out) {
  out->append(std::to_string(id));
  return AppendPoseNumbers(pose, out);
}

// The g2o prior lines; 3D with the identity offset of kIdentityOffsetLine.
constexpr char kIdentityOffsetLine[] = "PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n";

bool AppendPrior(const PosePrior3d& p, std::string* out) {
  out->append(std::to_string(p.id) + " 0");
  return AppendPoseNumbers(p.t_w, out) &&
         AppendUpperTriangle<6>(p.information, out);
}

bool AppendPrior(const PosePrior2d& p, std::string* out) {
  return AppendPose(p.id, Pose2d{p.x, p.y, p.yaw_radians}, out) &&
         AppendUpperTriangle<3>(p.information, out);
}

// The TUM line of a pose: the 3D pose with the id as timestamp; a 2D pose is
// lifted to the plane z = 0 (rotation about z by yaw).
bool AppendTumPose(int id, const Pose3d& pose, std::string* out) {
  return AppendPose(id, pose, out);
}

bool AppendTumPose(int id, const Pose2d& pose, std::string* out) {
  out->append(std::to_string(id));
  const double half_yaw = 0.5 * pose.yaw_radians;
  return AppendNumbers(
      {pose.x, pose.y, 0.0, 0.0, 0.0, std::sin(half_yaw), std::cos(half_yaw)},
      out);
}

bool AppendConstraint(const Constraint3d& c, std::string* out) {
  out->append(std::to_string(c.id_begin) + " " + std::to_string(c.id_end));
  return AppendNumbers({c.t_be.p.x(), c.t_be.p.y(), c.t_be.p.z(), c.t_be.q.x(),
                        c.t_be.q.y(), c.t_be.q.z(), c.t_be.q.w()},
                       out) &&
         AppendUpperTriangle<6>(c.information, out);
}

bool AppendConstraint(const Constraint2d& c, std::string* out) {
  out->append(std::to_string(c.id_begin) + " " + std::to_string(c.id_end));
  return AppendNumbers({c.x, c.y, c.yaw_radians}, out) &&
         AppendUpperTriangle<3>(c.information, out);
}

enum class PoseFormat { kCeres, kTum };

template <typename Poses>
bool FormatPoses(const std::string& filename, const Poses& poses,
                 const char* tag, std::string* out, std::string* error,
                 PoseFormat format = PoseFormat::kCeres) {
  for (const auto& [id, pose] : poses) {
    out->append(tag);
    const bool finite = format == PoseFormat::kTum
                            ? AppendTumPose(id, pose, out)
                            : AppendPose(id, pose, out);
    if (!finite) {
      *error = filename + ": refusing to write pose " + std::to_string(id) +
               ": it has a non-finite value";
      return false;
    }
    out->push_back('\n');
  }
  return true;
}

template <typename Constraints>
bool FormatConstraints(const std::string& filename,
                       const Constraints& constraints, const char* tag,
                       std::string* out, std::string* error) {
  for (size_t k = 0; k < constraints.size(); ++k) {
    out->append(tag);
    if (!AppendConstraint(constraints[k], out)) {
      *error = filename + ": refusing to write constraint " +
               std::to_string(k) + " (" +
               std::to_string(constraints[k].id_begin) + " -> " +
               std::to_string(constraints[k].id_end) +
               "): it has a non-finite value";
      return false;
    }
    out->push_back('\n');
  }
  return true;
}

// The FIX line, the priors (3D: after the identity offset they refer to).
template <typename Priors>
bool FormatPriors(const std::string& filename, const Priors& priors,
                  const std::vector<int>& fixed_ids, const char* tag,
                  const char* offset_line, std::string* out,
                  std::string* error) {
  if (!fixed_ids.empty()) {
    out->append("FIX");
    for (const int id : fixed_ids) out->append(" " + std::to_string(id));
    out->push_back('\n');
  }
  if (!priors.empty()) out->append(offset_line);
  for (size_t p = 0; p < priors.size(); ++p) {
    out->append(tag);
    if (!AppendPrior(priors[p], out)) {
      *error = filename + ": refusing to write prior " + std::to_string(p) +
               " (on " + std::to_string(priors[p].id) +
               "): it has a non-finite value";
      return false;
    }
    out->push_back('\n');
  }
  return true;
}

const char* VertexTag(const MapOfPoses&) { return "VERTEX_SE3:QUAT "; }
const char* VertexTag(const MapOfPoses2d&) { return "VERTEX_SE2 "; }
const char* EdgeTag(const VectorOfConstraints&) { return "EDGE_SE3:QUAT "; }
const char* EdgeTag(const VectorOfConstraints2d&) { return "EDGE_SE2 "; }

template <typename Poses>
bool WritePosesFile(const std::string& filename, const Poses& poses,
                    std::string* error) {
  CHECK(error != nullptr);
  std::string out;
  return FormatPoses(filename, poses, "", &out, error) &&
         WriteFileAtomically(filename, out, error);
}

template <typename Covariances>
bool WriteCovariancesFile(const std::string& filename,
                          const Covariances& covariances, std::string* error) {
  CHECK(error != nullptr);
  std::string out;
  for (const auto& [id, matrix] : covariances) {
    out.append(std::to_string(id));
    for (int r = 0; r < matrix.rows(); ++r) {
      for (int c = 0; c < matrix.cols(); ++c) {
        if (!AppendNumbers({matrix(r, c)}, &out)) {
          *error = filename + ": refusing to write the covariance of pose " +
                   std::to_string(id) + ": it has a non-finite value";
          return false;
        }
      }
    }
    out.push_back('\n');
  }
  return WriteFileAtomically(filename, out, error);
}

template <typename Poses>
bool WriteTumFile(const std::string& filename, const Poses& poses,
                  std::string* error) {
  CHECK(error != nullptr);
  std::string out;
  return FormatPoses(filename, poses, "", &out, error, PoseFormat::kTum) &&
         WriteFileAtomically(filename, out, error);
}

const char* PriorTag(const VectorOfPosePriors&) { return "EDGE_SE3_PRIOR "; }
const char* PriorTag(const VectorOfPosePriors2d&) { return "EDGE_SE2_PRIOR "; }
const char* OffsetLine(const VectorOfPosePriors&) {
  return kIdentityOffsetLine;
}
const char* OffsetLine(const VectorOfPosePriors2d&) { return ""; }

template <typename Poses, typename Constraints, typename Priors>
bool WriteG2oFile(const std::string& filename, const Poses& poses,
                  const Constraints& constraints, const Priors& priors,
                  const std::vector<int>& fixed_ids, std::string* error) {
  CHECK(error != nullptr);
  std::string out;
  return FormatPoses(filename, poses, VertexTag(poses), &out, error) &&
         FormatConstraints(filename, constraints, EdgeTag(constraints), &out,
                           error) &&
         FormatPriors(filename, priors, fixed_ids, PriorTag(priors),
                      OffsetLine(priors), &out, error) &&
         WriteFileAtomically(filename, out, error);
}

}  // namespace

bool WritePoses(const std::string& filename, const MapOfPoses& poses,
                std::string* error) {
  return WritePosesFile(filename, poses, error);
}

bool WritePoses(const std::string& filename, const MapOfPoses2d& poses,
                std::string* error) {
  return WritePosesFile(filename, poses, error);
}

bool WriteTum(const std::string& filename, const MapOfPoses& poses,
              std::string* error) {
  return WriteTumFile(filename, poses, error);
}

bool WriteTum(const std::string& filename, const MapOfPoses2d& poses,
              std::string* error) {
  return WriteTumFile(filename, poses, error);
}

bool WriteCovariances(const std::string& filename,
                      const MapOfCovariances& covariances, std::string* error) {
  return WriteCovariancesFile(filename, covariances, error);
}

bool WriteCovariances(const std::string& filename,
                      const MapOfCovariances2d& covariances,
                      std::string* error) {
  return WriteCovariancesFile(filename, covariances, error);
}

bool WriteG2o(const std::string& filename, const MapOfPoses& poses,
              const VectorOfConstraints& constraints, std::string* error) {
  return WriteG2oFile(filename, poses, constraints, VectorOfPosePriors(), {},
                      error);
}

bool WriteG2o(const std::string& filename, const MapOfPoses2d& poses,
              const VectorOfConstraints2d& constraints, std::string* error) {
  return WriteG2oFile(filename, poses, constraints, VectorOfPosePriors2d(), {},
                      error);
}

bool WriteG2o(const std::string& filename, const MapOfPoses& poses,
              const VectorOfConstraints& constraints,
              const VectorOfPosePriors& priors,
              const std::vector<int>& fixed_ids, std::string* error) {
  return WriteG2oFile(filename, poses, constraints, priors, fixed_ids, error);
}

bool WriteG2o(const std::string& filename, const MapOfPoses2d& poses,
              const VectorOfConstraints2d& constraints,
              const VectorOfPosePriors2d& priors,
              const std::vector<int>& fixed_ids, std::string* error) {
  return WriteG2oFile(filename, poses, constraints, priors, fixed_ids, error);
}

}  // namespace cbpgo
