// libFuzzer target: cbpgo::Solve on small graphs decoded from the bytes
// (2D and 3D, up to 32 vertices and 48 edges: parallel, reversed and
// self-loop edges, information from 1e-300 to 1e300 and indefinite, rotations
// at and near pi, translations up to 1e6, connected or not), every method
// (vb, cb-mcb, cb-fcb), the default and one decoded initialization, with and
// without a robust loss and with the robust back end; then the marginal
// covariances of a usable VB result. Each run must end with a documented
// TerminationType; a rejected input (false) must carry a message and leave
// the poses untouched; returned poses must be finite with unit quaternions;
// nothing may crash, hang, leak or hit undefined behaviour. The iterations
// are capped (kMaxIterations) so that an input costs milliseconds.
//
// Input format (fuzz/seeds/solver/*.bin; fuzz/make_solver_seeds.py writes
// them): a header, then records, each a tag byte and its payload, until the
// bytes run out (a truncated record is dropped).
//   header (2 bytes): flags, num_vertices
//     flags bit 0: 3D; bits 1-3: initialization (mod 5, Initialization order:
//       default, measurements, odometry, chordal, input); bits 4-6: loss
//       (mod 7, kLosses order).
//     vertex ids are 0 .. 1 + num_vertices % 31.
//   tag % 4 == 0: edge (15 bytes): begin, end (mod the vertex count), three
//     translation values (2 bytes each, DecodeTranslation), the rotation
//     angle (2 bytes, DecodeAngle) and axis (3 signed bytes; 2D: yaw =
//     angle), information exponent (10^(10 (e % 61) - 300)) and shape
//     (DecodeInformation).
//   tag % 4 == 1: vertex pose for initialization 'input' (12 bytes): id,
//     translation (6), angle (2), axis (3).
//   tag % 4 == 2: unary prior (14 bytes): id, motion as a vertex pose (11),
//     information exponent and shape as an edge's.
//   tag % 4 == 3: FIX (1 byte): id (held at its input pose; one without a
//     tag-1 pose is an input error).
// Seeds written before priors and FIX had no tag 2 or 3 records.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cbpgo/ceres_adapter/marginal_covariance.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/solver.h"
#include "fuzz/fuzz_checks.h"
#include "glog/logging.h"

namespace cbpgo {
namespace fuzz {
namespace {

constexpr int kMaxEdges = 48;
constexpr int kMaxIterations = 5;
const char* const kLosses[] = {"huber",  "cauchy", "soft_l1",      "arctan",
                               "tukey", "geman_mcclure", "huber"};

// Reads bytes front to back; past the end every read fails.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool Has(size_t n) const { return size_ - position_ >= n; }
  uint8_t Byte() { return data_[position_++]; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
};

// Two bytes: magnitude class, then a signed mantissa. Reaches 0, 1e-9 ..
// 1e6 and exactly +-1e6.
double DecodeTranslation(uint8_t kind, uint8_t value) {
  static const double kScale[] = {1.0, 1.0, 10.0, 1e-3, 1e3, 1e6, 1e-9, 0.0};
  if (kind == 255) return 1e6;
  if (kind == 254) return -1e6;
  return kScale[kind % 8] * (static_cast<int>(value) - 128) / 128.0;
}

// Two bytes: kind, value. Uniform in [-pi, pi), at +-pi, within 10^-k of
// +-pi, or tiny (10^-k).
double DecodeAngle(uint8_t kind, uint8_t value) {
  const double near = std::pow(10.0, -static_cast<double>(value % 16));
  switch (kind % 8) {
    case 4:
      return M_PI - near;
    case 5:
      return -(M_PI - near);
    case 6:
      return value % 2 ? M_PI : -M_PI;
    case 7:
      return near;
    default:
      return M_PI * (static_cast<int>(value) - 128) / 128.0;
  }
}

Eigen::Vector3d DecodeAxis(Reader* in) {
  Eigen::Vector3d axis;
  for (int i = 0; i < 3; ++i) {
    axis(i) = static_cast<int8_t>(in->Byte());
  }
  if (axis.norm() == 0.0) return Eigen::Vector3d::UnitZ();
  return axis.normalized();
}

// Scale 10^(10 (e % 61) - 300) times a shape: identity, g2o-like (rotation
// 1e4 times stiffer), correlated, nearly singular (one direction 1e-12),
// anisotropic over 1e-100 .. 1e100, indefinite, or not symmetric.
template <int N>
Eigen::Matrix<double, N, N> DecodeInformation(uint8_t exponent,
                                              uint8_t shape) {
  const double scale = std::pow(10.0, 10.0 * (exponent % 61) - 300.0);
  Eigen::Matrix<double, N, N> m = Eigen::Matrix<double, N, N>::Identity();
  switch (shape % 8) {
    case 1:
      for (int i = N / 2; i < N; ++i) m(i, i) = 1e4;
      break;
    case 2:
      m(0, 1) = m(1, 0) = 0.5;
      m(0, N - 1) = m(N - 1, 0) = -0.3;
      break;
    case 3:
      m(N - 1, N - 1) = 1e-12;
      break;
    case 4:
      m(0, 0) = 1e-100;
      m(N - 1, N - 1) = 1e100;
      break;
    case 5:
      m(1, 1) = -1.0;
      break;
    case 6:
      m(0, 1) = 0.1;  // m(1, 0) stays 0: not symmetric
      break;
    default:
      break;
  }
  return scale * m;
}

struct Decoded {
  int dimension = 2;
  Initialization initialization = Initialization::kDefault;
  std::string loss;
  VectorOfConstraints2d constraints2d;
  VectorOfConstraints constraints3d;
  VectorOfPosePriors2d priors2d;
  VectorOfPosePriors priors3d;
  std::vector<int> fixed_ids;
  MapOfPoses2d poses2d;
  MapOfPoses poses3d;
};

// The translation, angle and axis of a record.
void DecodeMotion(Reader* in, Eigen::Vector3d* t, double* angle,
                  Eigen::Vector3d* axis) {
  for (int i = 0; i < 3; ++i) {
    const uint8_t kind = in->Byte();
    (*t)(i) = DecodeTranslation(kind, in->Byte());
  }
  const uint8_t kind = in->Byte();
  *angle = DecodeAngle(kind, in->Byte());
  *axis = DecodeAxis(in);
}

Pose3d MakePose3d(const Eigen::Vector3d& t, double angle,
                  const Eigen::Vector3d& axis) {
  Pose3d pose;
  pose.p = t;
  pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)).normalized();
  return pose;
}

bool Decode(const uint8_t* data, size_t size, Decoded* graph) {
  Reader in(data, size);
  if (!in.Has(2)) return false;
  const uint8_t flags = in.Byte();
  const int num_vertices = 2 + in.Byte() % 31;
  graph->dimension = flags & 1 ? 3 : 2;
  graph->initialization = static_cast<Initialization>(((flags >> 1) & 7) % 5);
  graph->loss = kLosses[((flags >> 4) & 7) % 7];
  constexpr size_t kEdgeBytes = 15, kVertexBytes = 12, kPriorBytes = 14;
  int num_edges = 0;
  while (in.Has(1) && num_edges < kMaxEdges) {
    const uint8_t tag = in.Byte() % 4;
    if (tag == 0) {
      if (!in.Has(kEdgeBytes)) break;
      const int begin = in.Byte() % num_vertices;
      const int end = in.Byte() % num_vertices;
      Eigen::Vector3d t, axis;
      double angle;
      DecodeMotion(&in, &t, &angle, &axis);
      const uint8_t exponent = in.Byte();
      const uint8_t shape = in.Byte();
      if (graph->dimension == 2) {
        Constraint2d c;
        c.id_begin = begin;
        c.id_end = end;
        c.x = t.x();
        c.y = t.y();
        c.yaw_radians = angle;
        c.information = DecodeInformation<3>(exponent, shape);
        graph->constraints2d.push_back(c);
      } else {
        Constraint3d c;
        c.id_begin = begin;
        c.id_end = end;
        c.t_be = MakePose3d(t, angle, axis);
        c.information = DecodeInformation<6>(exponent, shape);
        graph->constraints3d.push_back(c);
      }
      ++num_edges;
    } else if (tag == 1) {
      if (!in.Has(kVertexBytes)) break;
      const int id = in.Byte() % num_vertices;
      Eigen::Vector3d t, axis;
      double angle;
      DecodeMotion(&in, &t, &angle, &axis);
      graph->poses2d[id] = Pose2d{t.x(), t.y(), angle};
      graph->poses3d[id] = MakePose3d(t, angle, axis);
    } else if (tag == 2) {
      if (!in.Has(kPriorBytes)) break;
      const int id = in.Byte() % num_vertices;
      Eigen::Vector3d t, axis;
      double angle;
      DecodeMotion(&in, &t, &angle, &axis);
      const uint8_t exponent = in.Byte();
      const uint8_t shape = in.Byte();
      PosePrior2d prior2d;
      prior2d.id = id;
      prior2d.x = t.x();
      prior2d.y = t.y();
      prior2d.yaw_radians = angle;
      prior2d.information = DecodeInformation<3>(exponent, shape);
      graph->priors2d.push_back(prior2d);
      PosePrior3d prior3d;
      prior3d.id = id;
      prior3d.t_w = MakePose3d(t, angle, axis);
      prior3d.information = DecodeInformation<6>(exponent, shape);
      graph->priors3d.push_back(prior3d);
    } else {
      if (!in.Has(1)) break;
      graph->fixed_ids.push_back(in.Byte() % num_vertices);
    }
  }
  return num_edges > 0;
}

bool IsDocumented(TerminationType type) {
  return type == TerminationType::CONVERGENCE ||
         type == TerminationType::NO_CONVERGENCE ||
         type == TerminationType::FAILURE ||
         type == TerminationType::INVALID_INPUT;
}

template <typename Map>
bool SamePoses(const Map& a, const Map& b);

bool SamePose(const Pose2d& a, const Pose2d& b) {
  return a.x == b.x && a.y == b.y && a.yaw_radians == b.yaw_radians;
}
bool SamePose(const Pose3d& a, const Pose3d& b) {
  return a.p == b.p && a.q.coeffs() == b.q.coeffs();
}

template <typename Map>
bool SamePoses(const Map& a, const Map& b) {
  if (a.size() != b.size()) return false;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j) {
    if (i->first != j->first || !SamePose(i->second, j->second)) return false;
  }
  return true;
}

template <typename Constraints, typename Priors, typename Poses,
          typename Covariances>
void RunAll(const Decoded& graph, const Constraints& constraints,
            const Priors& priors, const Poses& input) {
  std::shared_ptr<const ceres::LossFunction> loss;
  std::string error;
  Require(MakeLossFunction(graph.loss, 0.0, &loss, &error),
          "the fuzzer's loss names are valid");
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis,
        Method::kCycleBasedFundamentalBasis}) {
    for (int variant = 0; variant < 4; ++variant) {
      SolverOptions options;
      options.method = method;
      options.num_threads = 1;
      options.max_num_iterations = kMaxIterations;
      options.robust.max_rounds = 2;
      options.robust.max_gauss_newton_iterations = kMaxIterations;
      options.fixed_ids = graph.fixed_ids;
      if (variant == 1) options.initialization = graph.initialization;
      if (variant == 2) options.loss_function = loss;
      if (variant == 3) options.robust.enabled = true;
      Poses poses = input;
      SolverSummary summary;
      const bool solved =
          Solve(options, constraints, priors, &poses, &summary);
      // Names the run that broke an invariant, for the report of a finding.
      const auto Require = [&](bool condition, const char* what) {
        if (!condition) {
          std::fprintf(stderr, "%s, variant %d: %s (%s)\n",
                       MethodToString(method), variant,
                       TerminationTypeToString(summary.termination_type),
                       summary.message.c_str());
        }
        fuzz::Require(condition, what);
      };
      Require(IsDocumented(summary.termination_type),
              "a documented termination type");
      if (!solved) {
        Require(summary.termination_type == TerminationType::INVALID_INPUT,
                "false means INVALID_INPUT");
        Require(!summary.message.empty(), "a rejection has a message");
        Require(SamePoses(poses, input), "a rejection leaves the poses");
        continue;
      }
      Require(summary.termination_type != TerminationType::INVALID_INPUT,
              "true means the input was solved");
      Require(!poses.empty(), "a solve returns the poses");
      for (const auto& [id, pose] : poses) {
        Require(PoseIsFinite(pose), "returned poses are finite and unit");
      }
      if (method != Method::kVertexBased || !summary.IsSolutionUsable() ||
          variant != 0) {
        continue;
      }
      Covariances covariances;
      CovarianceSummary covariance_summary;
      CovarianceOptions covariance_options;
      covariance_options.num_threads = 1;
      if (ComputeCovariances(covariance_options, constraints, priors,
                             graph.fixed_ids, poses, {}, &covariances,
                             &covariance_summary)) {
        Require(covariances.size() == poses.size(), "a covariance per pose");
        for (const auto& [id, covariance] : covariances) {
          Require(covariance.allFinite(), "covariances are finite");
        }
      } else {
        Require(!covariance_summary.message.empty() && covariances.empty(),
                "a covariance error has a message and no result");
      }
    }
  }
}

}  // namespace
}  // namespace fuzz
}  // namespace cbpgo

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = 3;  // Ceres and the solvers log; keep quiet
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cbpgo::fuzz::Decoded graph;
  if (!cbpgo::fuzz::Decode(data, size, &graph)) return 0;
  if (graph.dimension == 2) {
    cbpgo::fuzz::RunAll<cbpgo::VectorOfConstraints2d,
                        cbpgo::VectorOfPosePriors2d, cbpgo::MapOfPoses2d,
                        cbpgo::MapOfCovariances2d>(
        graph, graph.constraints2d, graph.priors2d, graph.poses2d);
  } else {
    cbpgo::fuzz::RunAll<cbpgo::VectorOfConstraints, cbpgo::VectorOfPosePriors,
                        cbpgo::MapOfPoses, cbpgo::MapOfCovariances>(
        graph, graph.constraints3d, graph.priors3d, graph.poses3d);
  }
  return 0;
}
