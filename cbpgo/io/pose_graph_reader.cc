#include "cbpgo/io/pose_graph_reader.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "Eigen/Cholesky"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

enum class Kind {
  kVertex2d,
  kEdge2d,
  kVertex3d,
  kEdge3d,
  kFix,
  kPrior2d,
  kPrior3d,
  kOffset3d,
};

struct TagInfo {
  const char* name;
  Kind kind;
  bool toro;
  int num_fields;  // after the tag; -1: one or more (FIX)
};

// Field counts: 2D edge = 2 ids + 3 pose + 6 information; 3D g2o edge = 2 ids
// + 7 pose + 21; TORO 3D edge = 2 ids + 6 pose + 21; 2D prior = id + 3 + 6;
// 3D prior = id + offset id + 7 + 21; offset = id + 7.
constexpr TagInfo kTags[] = {
    {"VERTEX_SE2", Kind::kVertex2d, false, 4},
    {"EDGE_SE2", Kind::kEdge2d, false, 11},
    {"VERTEX_SE3:QUAT", Kind::kVertex3d, false, 8},
    {"EDGE_SE3:QUAT", Kind::kEdge3d, false, 30},
    {"VERTEX2", Kind::kVertex2d, true, 4},
    {"EDGE2", Kind::kEdge2d, true, 11},
    {"VERTEX3", Kind::kVertex3d, true, 7},
    {"EDGE3", Kind::kEdge3d, true, 29},
    {"FIX", Kind::kFix, false, -1},
    {"EDGE_SE2_PRIOR", Kind::kPrior2d, false, 10},
    {"EDGE_SE3_PRIOR", Kind::kPrior3d, false, 30},
    {"PARAMS_SE3OFFSET", Kind::kOffset3d, false, 8},
};

const TagInfo* FindTag(std::string_view name) {
  for (const TagInfo& tag : kTags) {
    if (name == tag.name) return &tag;
  }
  return nullptr;
}

bool IsBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Splits a line at blanks; a token starting with '#' ends the record.
void Tokenize(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    if (i == line.size() || line[i] == '#') break;
    const size_t begin = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    tokens->push_back(line.substr(begin, i - begin));
  }
}

// Parses one file's records. Every failure goes through Fail() so that the
// message always names the file and line.
class Parser {
 public:
  explicit Parser(const std::string& filename) : filename_(filename) {}

  bool Parse(const std::string& contents, PoseGraphFile* file);
  // The Ceres poses format (ReadPoses).
  template <typename Poses>
  bool ParsePoses(const std::string& contents, Poses* poses);
  const std::string& error() const { return error_; }

 private:
  // Tokenizes the next line that holds a record into tokens_, from *begin
  // (updated), counting lines. Returns false at the end of the contents.
  bool NextRecord(const std::string& contents, size_t* begin);
  bool ParsePose(Pose2d* pose);
  bool ParsePose(Pose3d* pose);
  bool Fail(const std::string& reason) {
    error_ = filename_ + ":" + std::to_string(line_) + ": " + reason;
    return false;
  }
  bool FailFile(const std::string& reason) {
    error_ = filename_ + ": " + reason;
    return false;
  }

  bool ParseId(std::string_view token, int* id);
  bool ParseDouble(std::string_view token, double* value);
  // Parses tokens_[first, first + n) as doubles.
  bool ParseDoubles(int first, int n, double* values);
  bool SetDimension(int dimension, const TagInfo& tag);
  bool ParseRecord(const TagInfo& tag, PoseGraphFile* file);
  bool AddVertex(int id);
  bool ParseEdgeIds(int* id_begin, int* id_end);
  bool ParseInformation(int first, bool toro_2d, int size, double* upper,
                        Eigen::MatrixXd* information);
  bool ParseQuaternion(int first, Eigen::Quaterniond* q);
  // x y yaw at tokens_[first...] and the information after them, into a
  // Constraint2d or PosePrior2d.
  template <typename Record>
  bool ParseSe2Measurement(int first, bool toro, Record* record);

  const std::string filename_;
  std::string error_;
  int line_ = 0;
  std::vector<std::string_view> tokens_;
  int dimension_ = 0;
  int dimension_line_ = 0;
  std::map<int, int> vertex_lines_;         // id -> line of its VERTEX record
  std::vector<std::pair<int, int>> fixed_;  // (id, line)
  // PARAMS_SE3OFFSET id -> (line, is the identity); the 3D priors' offset
  // ids and lines, checked at the end (the offset may follow its prior).
  std::map<int, std::pair<int, bool>> offsets_;
  std::vector<std::pair<int, int>> prior_offsets_;  // (offset id, line)
};

bool Parser::ParseId(std::string_view token, int* id) {
  const std::string text(token);
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  // The whole token must parse (an embedded NUL byte must not end it early).
  if (text.empty() || end != text.c_str() + text.size()) {
    return Fail("'" + text + "' is not an integer vertex id");
  }
  if (errno == ERANGE || value < 0 || value > std::numeric_limits<int>::max()) {
    return Fail("vertex id " + text + " is out of range [0, 2^31)");
  }
  *id = static_cast<int>(value);
  return true;
}

bool Parser::ParseDouble(std::string_view token, double* value) {
  const std::string text(token);
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    return Fail("'" + text + "' is not a number");
  }
  if (!std::isfinite(*value)) {
    return Fail("'" + text + "' is not finite");
  }
  return true;
}

bool Parser::ParseDoubles(int first, int n, double* values) {
  for (int i = 0; i < n; ++i) {
    if (!ParseDouble(tokens_[first + i], &values[i])) return false;
  }
  return true;
}

bool Parser::SetDimension(int dimension, const TagInfo& tag) {
  if (dimension_ == 0) {
    dimension_ = dimension;
    dimension_line_ = line_;
    return true;
  }
  if (dimension_ != dimension) {
    return Fail(std::to_string(dimension) + "D record " + tag.name + " in a " +
                std::to_string(dimension_) + "D file (" +
                std::to_string(dimension_) + "D since line " +
                std::to_string(dimension_line_) + ")");
  }
  return true;
}

bool Parser::AddVertex(int id) {
  const auto inserted = vertex_lines_.emplace(id, line_);
  if (!inserted.second) {
    return Fail("duplicate vertex id " + std::to_string(id) +
                " (first defined at line " +
                std::to_string(inserted.first->second) + ")");
  }
  return true;
}

bool Parser::ParseEdgeIds(int* id_begin, int* id_end) {
  if (!ParseId(tokens_[1], id_begin) || !ParseId(tokens_[2], id_end)) {
    return false;
  }
  if (*id_begin == *id_end) {
    return Fail("self-loop edge " + std::to_string(*id_begin) + " -> " +
                std::to_string(*id_end) + " (an edge needs two poses)");
  }
  return true;
}

// Reads an information matrix of `size` from its upper triangle (row-major) at
// tokens_[first...], or, for TORO 2D, from (xx, xy, yy, tt, xt, yt).
bool Parser::ParseInformation(int first, bool toro_2d, int size, double* upper,
                              Eigen::MatrixXd* information) {
  const int n = size * (size + 1) / 2;
  if (!ParseDoubles(first, n, upper)) return false;
  information->resize(size, size);
  if (toro_2d) {
    const double xx = upper[0], xy = upper[1], yy = upper[2], tt = upper[3],
                 xt = upper[4], yt = upper[5];
    *information << xx, xy, xt,  //
        xy, yy, yt,              //
        xt, yt, tt;
  } else {
    int k = 0;
    for (int r = 0; r < size; ++r) {
      for (int c = r; c < size; ++c, ++k) {
        (*information)(r, c) = upper[k];
        (*information)(c, r) = upper[k];
      }
    }
  }
  // Symmetric by construction; a failed Cholesky factorization means it is
  // not positive definite, so r^T Omega r would not be a squared norm.
  Eigen::LLT<Eigen::MatrixXd> llt(*information);
  if (llt.info() != Eigen::Success) {
    return Fail("information matrix is not positive definite");
  }
  return true;
}

bool Parser::ParseQuaternion(int first, Eigen::Quaterniond* q) {
  double v[4];  // x y z w
  if (!ParseDoubles(first, 4, v)) return false;
  *q = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
  // Scale by the largest component first: the squares of finite components
  // can overflow (1e308 gives norm inf and a NaN quaternion; found by
  // fuzz/pose_graph_fuzzer). The norm itself may then be inf, which is fine.
  const double largest = q->coeffs().cwiseAbs().maxCoeff();
  const double scaled_norm = largest > 0.0 ? (q->coeffs() / largest).norm() : 0;
  const double norm = largest * scaled_norm;
  if (!(norm >= 1e-6)) {
    return Fail("quaternion cannot be normalized (norm " +
                std::to_string(norm) + ")");
  }
  q->coeffs() = (q->coeffs() / largest) / scaled_norm;
  return true;
}

template <typename Record>
bool Parser::ParseSe2Measurement(int first, bool toro, Record* record) {
  double values[9];
  Eigen::MatrixXd information;
  if (!ParseDoubles(first, 3, values) ||
      !ParseInformation(first + 3, toro, 3, values + 3, &information)) {
    return false;
  }
  record->x = values[0];
  record->y = values[1];
  record->yaw_radians = values[2];
  record->information = information;
  return true;
}

bool Parser::ParseRecord(const TagInfo& tag, PoseGraphFile* file) {
  const int num_fields = static_cast<int>(tokens_.size()) - 1;
  if (tag.num_fields < 0) {
    if (num_fields < 1) return Fail("FIX needs at least one vertex id");
  } else if (num_fields != tag.num_fields) {
    return Fail(std::string(tag.name) + " needs " +
                std::to_string(tag.num_fields) +
                " fields after the tag, found " + std::to_string(num_fields));
  }
  double values[32];
  Eigen::MatrixXd information;
  switch (tag.kind) {
    case Kind::kFix: {
      for (int i = 1; i <= num_fields; ++i) {
        int id;
        if (!ParseId(tokens_[i], &id)) return false;
        fixed_.emplace_back(id, line_);
      }
      return true;
    }
    case Kind::kVertex2d: {
      int id;
      if (!SetDimension(2, tag) || !ParseId(tokens_[1], &id) ||
          !ParseDoubles(2, 3, values) || !AddVertex(id)) {
        return false;
      }
      Pose2d& pose = file->graph2d.poses[id];
      pose.x = values[0];
      pose.y = values[1];
      pose.yaw_radians = values[2];
      return true;
    }
    case Kind::kEdge2d: {
      Constraint2d constraint;
      if (!SetDimension(2, tag) ||
          !ParseEdgeIds(&constraint.id_begin, &constraint.id_end) ||
          !ParseSe2Measurement(3, tag.toro, &constraint)) {
        return false;
      }
      file->graph2d.constraints.push_back(constraint);
      file->graph2d.constraint_lines.push_back(line_);
      return true;
    }
    case Kind::kVertex3d: {
      int id;
      Pose3d pose;
      if (!SetDimension(3, tag) || !ParseId(tokens_[1], &id) ||
          !ParseDoubles(2, 3, values)) {
        return false;
      }
      pose.p = Eigen::Vector3d(values[0], values[1], values[2]);
      if (tag.toro) {
        if (!ParseDoubles(5, 3, values)) return false;
        pose.q = QuaternionFromRollPitchYaw(values[0], values[1], values[2]);
      } else if (!ParseQuaternion(5, &pose.q)) {
        return false;
      }
      if (!AddVertex(id)) return false;
      file->graph3d.poses[id] = pose;
      return true;
    }
    case Kind::kEdge3d: {
      Constraint3d constraint;
      if (!SetDimension(3, tag) ||
          !ParseEdgeIds(&constraint.id_begin, &constraint.id_end) ||
          !ParseDoubles(3, 3, values)) {
        return false;
      }
      constraint.t_be.p = Eigen::Vector3d(values[0], values[1], values[2]);
      int information_first;
      if (tag.toro) {
        if (!ParseDoubles(6, 3, values)) return false;
        constraint.t_be.q =
            QuaternionFromRollPitchYaw(values[0], values[1], values[2]);
        information_first = 9;
      } else {
        if (!ParseQuaternion(6, &constraint.t_be.q)) return false;
        information_first = 10;
      }
      if (!ParseInformation(information_first, false, 6, values,
                            &information)) {
        return false;
      }
      constraint.information = information;
      file->graph3d.constraints.push_back(constraint);
      file->graph3d.constraint_lines.push_back(line_);
      return true;
    }
    case Kind::kPrior2d: {
      PosePrior2d prior;
      if (!SetDimension(2, tag) || !ParseId(tokens_[1], &prior.id) ||
          !ParseSe2Measurement(2, false, &prior)) {
        return false;
      }
      file->graph2d.priors.push_back(prior);
      file->graph2d.prior_lines.push_back(line_);
      return true;
    }
    case Kind::kPrior3d: {
      PosePrior3d prior;
      int offset_id;
      if (!SetDimension(3, tag) || !ParseId(tokens_[1], &prior.id) ||
          !ParseId(tokens_[2], &offset_id) || !ParseDoubles(3, 3, values) ||
          !ParseQuaternion(6, &prior.t_w.q) ||
          !ParseInformation(10, false, 6, values + 3, &information)) {
        return false;
      }
      prior.t_w.p = Eigen::Vector3d(values[0], values[1], values[2]);
      prior.information = information;
      file->graph3d.priors.push_back(prior);
      file->graph3d.prior_lines.push_back(line_);
      prior_offsets_.emplace_back(offset_id, line_);
      return true;
    }
    case Kind::kOffset3d: {
      int id;
      Eigen::Quaterniond q;
      if (!SetDimension(3, tag) || !ParseId(tokens_[1], &id) ||
          !ParseDoubles(2, 3, values) || !ParseQuaternion(5, &q)) {
        return false;
      }
      const bool identity = values[0] == 0.0 && values[1] == 0.0 &&
                            values[2] == 0.0 && q.vec().isZero(1e-12);
      if (!offsets_.emplace(id, std::make_pair(line_, identity)).second) {
        return Fail("duplicate PARAMS_SE3OFFSET id " + std::to_string(id));
      }
      return true;
    }
  }
  return Fail("internal error: unhandled tag");
}

bool Parser::NextRecord(const std::string& contents, size_t* begin) {
  // A UTF-8 byte order mark would otherwise hide the first tag.
  if (*begin == 0 && contents.compare(0, 3, "\xEF\xBB\xBF") == 0) *begin = 3;
  while (*begin < contents.size()) {
    size_t end = contents.find('\n', *begin);
    if (end == std::string::npos) end = contents.size();
    ++line_;
    Tokenize(std::string_view(contents).substr(*begin, end - *begin), &tokens_);
    *begin = end + 1;
    if (!tokens_.empty()) return true;
  }
  return false;
}

// "id x y yaw_radians"
bool Parser::ParsePose(Pose2d* pose) {
  if (tokens_.size() != 4) {
    return Fail("a 2D pose needs 4 fields (id x y yaw_radians), found " +
                std::to_string(tokens_.size()));
  }
  double values[3];
  if (!ParseDoubles(1, 3, values)) return false;
  pose->x = values[0];
  pose->y = values[1];
  pose->yaw_radians = values[2];
  return true;
}

// "id x y z q_x q_y q_z q_w"
bool Parser::ParsePose(Pose3d* pose) {
  if (tokens_.size() != 8) {
    return Fail("a 3D pose needs 8 fields (id x y z q_x q_y q_z q_w), found " +
                std::to_string(tokens_.size()));
  }
  double values[3];
  if (!ParseDoubles(1, 3, values)) return false;
  pose->p = Eigen::Vector3d(values[0], values[1], values[2]);
  return ParseQuaternion(4, &pose->q);
}

template <typename Poses>
bool Parser::ParsePoses(const std::string& contents, Poses* poses) {
  size_t begin = 0;
  while (NextRecord(contents, &begin)) {
    int id;
    typename Poses::mapped_type pose;
    if (!ParsePose(&pose) || !ParseId(tokens_[0], &id) || !AddVertex(id)) {
      return false;
    }
    (*poses)[id] = pose;
  }
  if (poses->empty()) return FailFile("no poses");
  return true;
}

bool Parser::Parse(const std::string& contents, PoseGraphFile* file) {
  int num_unknown = 0;
  std::string first_unknown;
  int first_unknown_line = 0;
  std::vector<std::pair<std::string, int>> skipped_constraints;
  size_t begin = 0;
  while (NextRecord(contents, &begin)) {
    const TagInfo* tag = FindTag(tokens_[0]);
    if (tag == nullptr) {
      if (num_unknown++ == 0) {
        first_unknown = std::string(tokens_[0]);
        first_unknown_line = line_;
      }
      if (tokens_[0].substr(0, 5) == "EDGE_") {
        auto it = skipped_constraints.begin();
        while (it != skipped_constraints.end() && it->first != tokens_[0]) ++it;
        if (it == skipped_constraints.end()) {
          skipped_constraints.emplace_back(std::string(tokens_[0]), 1);
        } else {
          ++it->second;
        }
      }
      continue;
    }
    if (!ParseRecord(*tag, file)) return false;
  }
  if (num_unknown > 0) {
    LOG(WARNING) << filename_ << ": skipped " << num_unknown
                 << " line(s) with an unknown tag; the first is '"
                 << first_unknown << "' at line " << first_unknown_line;
  }

  file->dimension = dimension_;
  file->graph2d.skipped_constraint_lines = skipped_constraints;
  file->graph3d.skipped_constraint_lines = skipped_constraints;
  const bool has_vertices = !vertex_lines_.empty();
  file->graph2d.has_vertices = has_vertices && dimension_ == 2;
  file->graph3d.has_vertices = has_vertices && dimension_ == 3;
  const std::vector<std::pair<int, int>> edges = EdgeEndpoints(*file);
  const std::vector<int>& lines = dimension_ == 2
                                      ? file->graph2d.constraint_lines
                                      : file->graph3d.constraint_lines;
  if (edges.empty()) {
    return FailFile("no edges (a pose graph needs at least one)");
  }

  // Checked after the whole file: VERTEX lines may follow the edges.
  std::set<int> endpoints;
  for (size_t k = 0; k < edges.size(); ++k) {
    for (const int id : {edges[k].first, edges[k].second}) {
      endpoints.insert(id);
      if (has_vertices && vertex_lines_.count(id) == 0) {
        line_ = lines[k];
        return Fail("edge " + std::to_string(edges[k].first) + " -> " +
                    std::to_string(edges[k].second) + ": vertex " +
                    std::to_string(id) + " has no VERTEX line");
      }
    }
  }
  std::vector<int>& fixed_ids =
      dimension_ == 2 ? file->graph2d.fixed_ids : file->graph3d.fixed_ids;
  std::set<int> seen;
  for (const auto& [id, line] : fixed_) {
    if (vertex_lines_.count(id) == 0 && endpoints.count(id) == 0) {
      line_ = line;
      return Fail("FIX of unknown vertex " + std::to_string(id));
    }
    if (seen.insert(id).second) fixed_ids.push_back(id);
  }

  // Priors: on a known vertex, 3D ones with a known identity offset.
  std::vector<int> prior_ids;
  const std::vector<int>& prior_lines =
      dimension_ == 2 ? file->graph2d.prior_lines : file->graph3d.prior_lines;
  for (const auto& p : file->graph2d.priors) prior_ids.push_back(p.id);
  for (const auto& p : file->graph3d.priors) prior_ids.push_back(p.id);
  for (size_t p = 0; p < prior_ids.size(); ++p) {
    const bool known = has_vertices ? vertex_lines_.count(prior_ids[p]) > 0
                                    : endpoints.count(prior_ids[p]) > 0;
    if (!known) {
      line_ = prior_lines[p];
      return Fail("prior on unknown vertex " + std::to_string(prior_ids[p]) +
                  (has_vertices ? " (no VERTEX line)" : " (on no edge)"));
    }
  }
  for (const auto& [offset_id, line] : prior_offsets_) {
    line_ = line;
    const auto offset = offsets_.find(offset_id);
    if (offset == offsets_.end()) {
      return Fail("EDGE_SE3_PRIOR refers to offset " +
                  std::to_string(offset_id) + ", which no PARAMS_SE3OFFSET "
                  "line defines");
    }
    if (!offset->second.second) {
      return Fail("EDGE_SE3_PRIOR with the non-identity offset " +
                  std::to_string(offset_id) + " (PARAMS_SE3OFFSET at line " +
                  std::to_string(offset->second.first) +
                  "): only the identity offset is supported");
    }
  }
  return true;
}

bool ReadContents(const std::string& filename, std::string* contents,
                  std::string* error) {
  struct stat info;
  if (stat(filename.c_str(), &info) != 0) {
    *error = filename + ": cannot open: " + std::strerror(errno);
    return false;
  }
  if (S_ISDIR(info.st_mode)) {
    *error = filename + ": cannot read: is a directory";
    return false;
  }
  std::ifstream stream(filename, std::ios::binary);
  if (!stream) {
    *error = filename + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::ostringstream buffer;
  buffer << stream.rdbuf();
  if (stream.bad()) {
    *error = filename + ": read error";
    return false;
  }
  *contents = buffer.str();
  return true;
}

}  // namespace

namespace {

template <typename Poses>
bool ParsePosesString(const std::string& contents, const std::string& name,
                      Poses* poses, std::string* error) {
  CHECK(poses != nullptr);
  CHECK(error != nullptr);
  poses->clear();
  Poses parsed;
  Parser parser(name);
  if (!parser.ParsePoses(contents, &parsed)) {
    *error = parser.error();
    return false;
  }
  *poses = std::move(parsed);
  return true;
}

template <typename Poses>
bool ReadPosesFile(const std::string& filename, Poses* poses,
                   std::string* error) {
  CHECK(poses != nullptr);
  CHECK(error != nullptr);
  poses->clear();
  std::string contents;
  if (!ReadContents(filename, &contents, error)) return false;
  return ParsePosesString(contents, filename, poses, error);
}

}  // namespace

bool ReadPoses(const std::string& filename, MapOfPoses* poses,
               std::string* error) {
  return ReadPosesFile(filename, poses, error);
}

bool ReadPoses(const std::string& filename, MapOfPoses2d* poses,
               std::string* error) {
  return ReadPosesFile(filename, poses, error);
}

bool ReadPosesFromString(const std::string& contents, const std::string& name,
                         MapOfPoses* poses, std::string* error) {
  return ParsePosesString(contents, name, poses, error);
}

bool ReadPosesFromString(const std::string& contents, const std::string& name,
                         MapOfPoses2d* poses, std::string* error) {
  return ParsePosesString(contents, name, poses, error);
}

std::vector<std::pair<int, int>> EdgeEndpoints(const PoseGraphFile& file) {
  if (file.dimension == 2) return EdgeEndpoints(file.graph2d.constraints);
  if (file.dimension == 3) return EdgeEndpoints(file.graph3d.constraints);
  return {};
}

Eigen::Quaterniond QuaternionFromRollPitchYaw(double roll, double pitch,
                                              double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .normalized();
}

bool ReadPoseGraphFile(const std::string& filename, PoseGraphFile* file,
                       std::string* error) {
  CHECK(file != nullptr);
  CHECK(error != nullptr);
  *file = PoseGraphFile();
  std::string contents;
  if (!ReadContents(filename, &contents, error)) return false;
  return ReadPoseGraphFromString(contents, filename, file, error);
}

bool ReadPoseGraphFromString(const std::string& contents,
                             const std::string& name, PoseGraphFile* file,
                             std::string* error) {
  CHECK(file != nullptr);
  CHECK(error != nullptr);
  *file = PoseGraphFile();
  PoseGraphFile parsed;
  Parser parser(name);
  if (!parser.Parse(contents, &parsed)) {
    *error = parser.error();
    return false;
  }
  *file = std::move(parsed);
  return true;
}

namespace {

// One of the graphs of a file of the expected dimension.
template <typename Graph>
bool ReadPoseGraphOfDimension(const std::string& filename, int dimension,
                              Graph PoseGraphFile::* member, Graph* graph,
                              std::string* error) {
  CHECK(graph != nullptr);
  *graph = Graph();
  PoseGraphFile file;
  if (!ReadPoseGraphFile(filename, &file, error)) return false;
  if (file.dimension != dimension) {
    *error = filename + ": is a " + std::to_string(file.dimension) +
             "D pose graph; expected " + std::to_string(dimension) + "D";
    return false;
  }
  *graph = std::move(file.*member);
  return true;
}

}  // namespace

bool ReadPoseGraph2d(const std::string& filename, PoseGraph2d* graph,
                     std::string* error) {
  return ReadPoseGraphOfDimension(filename, 2, &PoseGraphFile::graph2d, graph,
                                  error);
}

bool ReadPoseGraph3d(const std::string& filename, PoseGraph3d* graph,
                     std::string* error) {
  return ReadPoseGraphOfDimension(filename, 3, &PoseGraphFile::graph3d, graph,
                                  error);
}

}  // namespace cbpgo
