// Fixed vertices (SolverOptions::fixed_ids, g2o FIX) and unary priors in
// every method: the optimum of small graphs with priors against GTSAM's, the
// fixed poses returned bit for bit, graphs that only the fixed vertices or
// the priors hold together, and the inputs rejected.

#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

struct Edge2d {
  int i, j;
  double z[3];  // x y yaw
  double information[6];  // upper triangle, row-major
};
struct Prior2d {
  int id;
  double z[3];
  double information[6];
};
struct Row2d {
  int id;
  double pose[3];
};
struct Edge3d {
  int i, j;
  double z[7];  // x y z qx qy qz qw
  double information[21];
};
struct Prior3d {
  int id;
  double z[7];
  double information[21];
};
struct Row3d {
  int id;
  double pose[7];
};

// The graphs and GTSAM's optimum, printed by test/gtsam_prior_reference.py
// (GTSAM 4.3: BetweenFactor + PriorFactor, Levenberg-Marquardt with relative
// and absolute error tolerances 1e-15 / 1e-16; GTSAM's Pose2 / Pose3 charts
// are the exact Log, so it minimizes the same f). kGtsamF*: cbpgo's f
// evaluated (in Python) on GTSAM's poses; equal to twice GTSAM's error.
// 2D. 2D: GTSAM error 1.29150262382417 (x 2 = 2.5830052476483401), cbpgo f on GTSAM's poses 2.5830052476483685
constexpr double kGtsamF2d = 2.5830052476483685;
const Edge2d kEdges2d[] = {
  {0, 1, {1.0503382120626035, -0.032759548470914161, 0.35279529001156879}, {195.61245780840454, 16.651038206165428, 9.1556892242276788, 46.834909149947791, 7.1849365763345174, 168.02956840178638}},
  {1, 2, {0.95094138960408769, 0.22924916405153226, 0.49657242763545084}, {31.44986453713749, 10.91231562906491, 4.5327159421832217, 155.18494829156526, 5.6307273509005817, 29.025430632876027}},
  {2, 3, {0.912658587867758, -0.081907641280080407, 0.61735763598722992}, {84.291377641947165, -10.739581640490886, -19.297250643467756, 51.905103135303257, -17.436250956743375, 59.08398184060664}},
  {3, 4, {1.0789140567838711, 0.037103523977020672, 0.46654831799529117}, {101.28502071104731, 35.928488585955073, 15.900279402594682, 59.098545179761388, -7.5176066947793831, 66.897107295280648}},
  {4, 5, {1.0120192806480597, 0.2623859583377175, 0.36485291460946451}, {47.603739921419084, 9.0926157086251358, -3.3335282066438183, 39.860808058404871, 9.0631920536916031, 85.038388205740361}},
  {2, 0, {-1.6318537955413455, 1.1818056446463152, -0.87314279947913132}, {27.466257674663019, -0.63076281895589315, -4.1688061698658245, 36.067933894449745, -10.813227421422754, 60.27498740740922}},
  {1, 4, {2.3476706359566268, 1.420732787386715, 1.5621991671909592}, {50.442684275059626, -20.94908207658014, 27.707594877496366, 64.1057984609333, -17.862644649207258, 118.81393133578406}},
  {5, 3, {-1.7485867321807389, 1.0385511138083756, -0.93944162192292424}, {57.053819491754496, -40.102798560076096, 18.487491138504438, 88.999168862878903, -5.6058504045662287, 66.600690286869437}},
};
const Prior2d kPriors2d[] = {
  {0, {-0.013219098085187727, -0.0048885613821361114, -0.018777482468081589}, {4.577523208221427, -0.037944225038905023, 1.6971244733063795, 6.1829834404028983, 0.0089173011463317617, 6.6091674260803801}},
  {3, {2.9636573367419414, 1.0410128250318549, 1.582189591892561}, {7.2356406385611161, 3.5502428310091676, -1.8316712017842542, 5.432005152949686, -1.6312103691668032, 4.2385713085599521}},
  {5, {1.6207794355173664, 2.9547685415578697, 2.4082291866127168}, {4, 0, 0, 4, 0, 9.9999999999999995e-07}},
};
const Row2d kGtsamPoses2d[] = {
  {0, {0.038306185647760851, -0.17151007022900913, 0.042591575079660458}},
  {1, {1.1170592853299397, -0.20112013414149252, 0.41303536926403767}},
  {2, {1.920706446119286, 0.37792464050188002, 0.90080733141114622}},
  {3, {2.6023293509365995, 0.99882059905654774, 1.4892770001502045}},
  {4, {2.6564131087087977, 2.0680738216454273, 1.986924755267109}},
  {5, {2.0017884304766635, 2.9333296266026085, 2.4046814979695781}},
};

// 3D. 3D: GTSAM error 1.0503826909859426 (x 2 = 2.1007653819718852), cbpgo f on GTSAM's poses 2.1007653819718852
constexpr double kGtsamF3d = 2.1007653819718852;
const Edge3d kEdges3d[] = {
  {0, 1, {0.8712075675726515, 0.22131469754408539, 0.26305533488887833, -0.089909479827074187, -0.24089481815163627, -0.020064094200178104, 0.96616944898337653}, {52.470091067834005, 20.481973665192633, 16.22492458162634, 11.907637008496293, -26.628498113919608, 8.762402099481081, 76.030586752683078, 9.7155226717676584, -39.123289769106485, -18.32397824136358, -11.027508199722817, 50.072171530492824, 19.356688724940806, 4.3011769787182903, -2.3351150624603165, 89.430104860177266, -0.01144351674049332, 28.541360378552451, 71.859627722454476, 0.95515667621232159, 67.932226578532621}},
  {1, 2, {0.94081299853033562, 0.24583047211801101, 0.31334613347099227, 0.13440337785865078, -0.11091542904122666, 0.028639011661628598, 0.98428314352722235}, {50.447614490183611, -26.168325251475075, 0.027602389365370319, 20.217381123858619, 6.252121345671231, -7.9441530183250721, 93.498161410723597, -15.047011271115071, -6.2272971279601315, -20.579402422556598, 27.626441168479111, 55.926860096999711, 7.0629701530743363, 16.252574382794648, -1.0929064586647477, 58.778858427713239, 0.27500461706177332, -5.7706534986272491, 41.280568862869067, -14.858711624492695, 50.209355502544085}},
  {2, 3, {1.0174754976003857, 0.30118783209073913, 0.0057182670958607611, -0.35961967434468878, 0.0096435647200010573, 0.034343679435621589, 0.93241686126245826}, {33.868946901834711, 10.886167907965945, 0.52738394086895424, -13.113985992919272, -5.2379569855292072, -0.27778789376398655, 76.984474012167937, 16.405791041949065, 23.147182802003641, 14.516377851877513, -10.591920336382357, 45.852106004483495, 4.4703434680414267, 3.7538823600710653, -4.2090231362221227, 63.377543699492705, 12.997342991485221, -6.0335114077012664, 52.776029730864522, -0.49575639710398328, 24.265591974947526}},
  {3, 4, {1.0141641271615549, 0.31089635204556315, 0.14867491356882068, 0.12269072244266131, 0.062835584115459239, 0.16710905855946184, 0.97625469962645361}, {45.826312323168182, 15.669250516930077, -2.6753793617499904, 21.696930670664244, -10.88967254268546, -23.953887012547458, 44.513074497674488, 4.5276341538237492, 11.547089102240145, 14.564583347952864, -19.766255071671821, 96.087039894237876, 49.597226834483934, -13.725187970593558, -9.7778597038745154, 82.809379979915079, -28.824483140812411, -35.325993777285092, 66.933608858212523, 6.0696631192829518, 60.378116174878038}},
  {4, 5, {1.0106352801770697, -0.19689757218867085, -0.11110478546742818, -0.19489213063462901, 0.13967093606615594, -0.31934424535733785, 0.91680332677856857}, {33.410341642764728, 10.366069764497549, 5.8592786059864803, 15.700564555394736, -2.1254016446947066, -11.58166306283546, 42.919770890385479, 10.693942966338625, 21.564212100091581, -9.5631174244542265, -15.324003180975268, 25.586552036810208, 8.7342048624212865, -4.7302693496292623, -9.4990710179628373, 83.559678250711784, -34.254832012622913, -15.99432517802753, 59.485567287508339, 10.712676283518439, 88.575049313700703}},
  {3, 0, {-2.9793053247959733, -0.55730249318138214, -0.048056431788744094, 0.31308399485408084, 0.34358539106746683, 0.080677990585254017, 0.88171341888753818}, {48.120375509654295, 5.2837035305069682, 7.5081996855339659, 1.9066283628995082, 9.9788412957507457, -1.4017717627608606, 58.297506641305446, -11.816351269153111, 20.720074230840098, 3.441622897320658, -2.4382450353070291, 34.676770616669749, -10.217024330128297, 2.2775439718002377, -0.088172957584511408, 47.639511472491911, 3.3830803403016323, -2.7379453310671305, 76.183276405823364, 17.148193186759855, 49.753736985151406}},
  {1, 5, {3.8701752962862477, 1.0209835873677453, 0.61366897353666994, -0.33733250590968378, 0.047299438799629473, -0.1967659052529715, 0.91937626795339455}, {46.028437636517374, -4.9194874120207706, 8.21440970039869, 16.923640720546754, -4.1420747375499101, -9.1646129130816334, 40.177276153067695, -13.919933626477469, 7.8852788814176957, 12.653497217019464, -4.2737625710495637, 107.36963178645433, 21.766180817994854, -19.092018568223423, 32.864317009893568, 88.532291059402979, 29.605070532054288, 25.550837360596489, 55.413990228406774, 1.9580963294426215, 61.250315583062765}},
  {4, 2, {-2.0315689450449295, 0.0082444293307183183, -0.35535862415751929, 0.24307533006895085, -0.12632897463609177, -0.13620585372661567, 0.95205217267220599}, {56.524422224874762, 11.719519971848349, -26.098508439390887, -1.0585776052275437, -22.176510927632243, 8.9113657947960796, 82.641135735002422, -7.7754686558626354, -10.059299565298964, 11.077117233435649, 12.356219015795855, 71.542247617088648, -7.7582511980615729, 35.023068499841813, -16.514199764173345, 40.027566894913008, -4.7453589343425202, -14.383333288048101, 74.771388601273941, 0.369118880149372, 78.101682474686399}},
};
const Prior3d kPriors3d[] = {
  {0, {-0.41177702473374617, -0.032693285976252533, 0.33592218936768614, -0.045192545290302324, 0.0041334683101316178, 0.056524585835458996, 0.99736929945033048}, {6.0366344718099825, -1.7422313061750636, 0.13622850655028307, -2.0506820757306241, 1.9179448781904938, -1.4731662801610184, 4.8854289007313607, 1.1534294270821048, 0.33528641895562283, -2.9854517146751762, 2.205262110111998, 8.2441196262860643, -0.28304909432010261, -0.90460399140000491, 1.5666077900318507, 9.0005071710499571, -0.93627225600083175, -0.31258368557879812, 12.10975746304384, -4.2370446603403984, 5.1100718538494512}},
  {2, {1.4717898184764473, 0.39649410543071073, 1.2314368929826907, 0.13378316379677108, -0.31973001622028174, -0.0026506213915420233, 0.93801266303741515}, {3.5543557646564872, 0.55659716032531814, 0.47788231844591522, -0.83830079918623801, -1.0013930770963062, 0.98196074834553937, 4.4057989992320223, -1.151586906844587, 1.2980226492638418, 0.27542589826921371, 2.0508960080882011, 9.6370828276349272, -1.0570428175876607, -0.16694887533824077, 0.54327849440512688, 12.24316947084462, 5.2660995704024369, -1.593701038849126, 6.8288042466868575, 0.84101304566113411, 10.760304428907578}},
  {5, {3.6566538566614666, 0.67150670876811902, 2.7656246268013693, -0.29413361846867214, -0.14831412510568484, -0.27447044524302444, 0.90341259093990756}, {4, 0, 0, 0, 0, 0, 4, 0, 0, 0, 0, 4, 0, 0, 0, 9.9999999999999995e-07, 0, 0, 9.9999999999999995e-07, 0, 9.9999999999999995e-07}},
};
const Row3d kGtsamPoses3d[] = {
  {0, {-0.35464904752074439, 0.036829427313237802, 0.27908525598922851, 0.063571830637087573, 0.015045392195704116, -0.0069033862667506173, 0.99783996802151542}},
  {1, {0.56938097246340991, 0.18900197472765809, 0.53908514365001559, -0.018357991694058599, -0.22645723515472632, -0.057515542906133622, 0.97214817137679721}},
  {2, {1.3208507802054543, 0.34635974609802739, 1.2265352841804331, 0.094846664199858266, -0.33484495525751173, -0.0019289437614261108, 0.93748559743855242}},
  {3, {2.1263136254708894, 0.54922399239355657, 1.8852705526733129, -0.265300325508041, -0.3128305194301188, -0.091786992276495435, 0.90737420695501592}},
  {4, {2.9176181794824227, 0.87248966314653953, 2.4193905891184428, -0.18379384887722916, -0.23334441264983738, 0.062741025390024394, 0.95280311184053379}},
  {5, {3.8631567641880613, 0.83933592914896582, 2.7948587011773331, -0.29163582454571807, -0.15365935100782804, -0.32171145904615078, 0.88760300067529552}},
};

template <int N>
Eigen::Matrix<double, N, N> FromUpper(const double* upper) {
  Eigen::Matrix<double, N, N> m;
  int k = 0;
  for (int r = 0; r < N; ++r) {
    for (int c = r; c < N; ++c, ++k) m(r, c) = m(c, r) = upper[k];
  }
  return m;
}

Pose3d ToPose(const double* v) {
  Pose3d pose;
  pose.p = Eigen::Vector3d(v[0], v[1], v[2]);
  pose.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized();
  return pose;
}

struct Graph2d {
  using PosesType = MapOfPoses2d;
  VectorOfConstraints2d constraints;
  VectorOfPosePriors2d priors;
  MapOfPoses2d gtsam;
};

struct Graph3d {
  using PosesType = MapOfPoses;
  VectorOfConstraints constraints;
  VectorOfPosePriors priors;
  MapOfPoses gtsam;
};

Graph2d GtsamGraph2d() {
  Graph2d g;
  for (const Edge2d& e : kEdges2d) {
    Constraint2d c;
    c.id_begin = e.i;
    c.id_end = e.j;
    c.x = e.z[0];
    c.y = e.z[1];
    c.yaw_radians = e.z[2];
    c.information = FromUpper<3>(e.information);
    g.constraints.push_back(c);
  }
  for (const Prior2d& p : kPriors2d) {
    PosePrior2d prior;
    prior.id = p.id;
    prior.x = p.z[0];
    prior.y = p.z[1];
    prior.yaw_radians = p.z[2];
    prior.information = FromUpper<3>(p.information);
    g.priors.push_back(prior);
  }
  for (const Row2d& r : kGtsamPoses2d) {
    g.gtsam[r.id] = Pose2d{r.pose[0], r.pose[1], r.pose[2]};
  }
  return g;
}

Graph3d GtsamGraph3d() {
  Graph3d g;
  for (const Edge3d& e : kEdges3d) {
    Constraint3d c;
    c.id_begin = e.i;
    c.id_end = e.j;
    c.t_be = ToPose(e.z);
    c.information = FromUpper<6>(e.information);
    g.constraints.push_back(c);
  }
  for (const Prior3d& p : kPriors3d) {
    PosePrior3d prior;
    prior.id = p.id;
    prior.t_w = ToPose(p.z);
    prior.information = FromUpper<6>(p.information);
    g.priors.push_back(prior);
  }
  for (const Row3d& r : kGtsamPoses3d) g.gtsam[r.id] = ToPose(r.pose);
  return g;
}

const Method kMethods[] = {Method::kVertexBased,
                           Method::kCycleBasedMinimumBasis,
                           Method::kCycleBasedFundamentalBasis};

SolverOptions TightOptions(Method method) {
  SolverOptions options;
  options.method = method;
  options.max_num_iterations = 100;
  // Tight, but not below what CB's line search can still resolve at the
  // optimum (f then agrees with GTSAM's to ~1e-14 anyway).
  options.step_tolerance = 1e-8;
  options.constraint_tolerance = 1e-8;
  options.num_threads = 1;
  return options;
}

double Distance(const Pose2d& a, const Pose2d& b) {
  return (ToSE2(a).Inverse() * ToSE2(b)).Log().norm();
}
double Distance(const Pose3d& a, const Pose3d& b) {
  return (ToSE3(a).Inverse() * ToSE3(b)).Log().norm();
}

// The f each method reached, in the XML report (--gtest_output=xml).
void RecordFinalCost(Method method, double cost) {
  char value[32];
  std::snprintf(value, sizeof(value), "%.17g", cost);
  ::testing::Test::RecordProperty(
      std::string("final_cost_") + MethodToString(method), value);
}

template <typename Graph>
void ExpectGtsamOptimum(const Graph& graph, double gtsam_f) {
  // Our objective on GTSAM's poses is the f GTSAM reached.
  EXPECT_NEAR(Objective(graph.gtsam, graph.constraints, graph.priors), gtsam_f,
              1e-12 * gtsam_f);
  for (const Method method : kMethods) {
    SCOPED_TRACE(MethodToString(method));
    typename Graph::PosesType poses;
    SolverSummary summary;
    ASSERT_TRUE(Solve(TightOptions(method), graph.constraints, graph.priors,
                      &poses, &summary));
    ASSERT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_EQ(summary.num_priors, 3);
    EXPECT_EQ(summary.num_fixed_vertices, 0);
    EXPECT_EQ(summary.num_vertices, 6);
    EXPECT_EQ(summary.num_edges, 8);
    // Ground + 6 vertices, 8 edges + 3 priors: nu = 11 - 7 + 1.
    EXPECT_EQ(summary.nu, 5);
    EXPECT_NEAR(summary.final_cost, gtsam_f, 1e-9 * gtsam_f);
    RecordFinalCost(method, summary.final_cost);
    EXPECT_NEAR(Objective(poses, graph.constraints, graph.priors),
                summary.final_cost, 1e-12 * gtsam_f);
    ASSERT_EQ(poses.size(), graph.gtsam.size());
    for (const auto& [id, pose] : graph.gtsam) {
      EXPECT_LT(Distance(poses.at(id), pose), 1e-6) << "vertex " << id;
    }
  }
}

TEST(SolverPriorsTest, EveryMethodReachesGtsamsOptimum2d) {
  ExpectGtsamOptimum(GtsamGraph2d(), kGtsamF2d);
}

TEST(SolverPriorsTest, EveryMethodReachesGtsamsOptimum3d) {
  ExpectGtsamOptimum(GtsamGraph3d(), kGtsamF3d);
}

// Every initialization a method has.
std::vector<Initialization> InitializationsOf(Method method) {
  std::vector<Initialization> result = {Initialization::kOdometry,
                                        Initialization::kChordal,
                                        Initialization::kInput};
  if (method != Method::kVertexBased) {
    result.push_back(Initialization::kMeasurements);
  }
  return result;
}

// Poses off GTSAM's optimum (so that the fixed ones are not at it).
MapOfPoses2d Perturbed(const MapOfPoses2d& poses) {
  MapOfPoses2d result = poses;
  int k = 0;
  for (auto& [id, pose] : result) {
    pose.x += 0.1 * std::sin(1.0 + k);
    pose.y -= 0.07 * std::cos(2.0 * k);
    pose.yaw_radians += 0.05 * std::sin(3.0 * k++);
  }
  return result;
}
MapOfPoses Perturbed(const MapOfPoses& poses) {
  MapOfPoses result = poses;
  int k = 0;
  for (auto& [id, pose] : result) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int a = 0; a < 6; ++a) xi[a] = 0.05 * std::sin(1.0 + 7 * k + a);
    pose = ToPose3d(ToSE3(pose) * SE3<double>::Exp(xi));
    ++k;
  }
  return result;
}

bool BitwiseEqual(const Pose2d& a, const Pose2d& b) {
  return a.x == b.x && a.y == b.y && a.yaw_radians == b.yaw_radians;
}
bool BitwiseEqual(const Pose3d& a, const Pose3d& b) {
  return a.p == b.p && a.q.coeffs() == b.q.coeffs();
}

// FIX on `fixed` (with or without the priors): every method and
// initialization returns the fixed poses bit for bit, and all reach one f.
template <typename Graph>
void ExpectFixedHeld(const Graph& graph, const std::vector<int>& fixed,
                     bool with_priors) {
  const auto input = Perturbed(graph.gtsam);
  const decltype(graph.priors) no_priors;
  const auto& priors = with_priors ? graph.priors : no_priors;
  double reference_f = -1.0;
  for (const Method method : kMethods) {
    for (const Initialization initialization : InitializationsOf(method)) {
      SCOPED_TRACE(std::string(MethodToString(method)) + " init " +
                   InitializationToString(initialization));
      SolverOptions options = TightOptions(method);
      // Converged f agrees to ~1e-12 anyway; 1e-10 is below what CB's line
      // search resolves from some starts.
      options.step_tolerance = options.constraint_tolerance = 1e-7;
      options.initialization = initialization;
      options.fixed_ids = fixed;
      auto poses = input;
      typename Graph::PosesType initial;
      SolverSummary summary;
      ASSERT_TRUE(Solve(options, graph.constraints, priors, &poses, &summary,
                        &initial))
          << summary.message;
      ASSERT_TRUE(summary.converged()) << summary.FullReport();
      EXPECT_EQ(summary.num_fixed_vertices,
                static_cast<int>(std::set<int>(fixed.begin(), fixed.end())
                                     .size()));
      ASSERT_EQ(poses.size(), input.size());
      ASSERT_EQ(initial.size(), input.size());
      for (const int id : fixed) {
        EXPECT_TRUE(BitwiseEqual(poses.at(id), input.at(id))) << "vertex " << id;
        EXPECT_TRUE(BitwiseEqual(initial.at(id), input.at(id)))
            << "vertex " << id;
      }
      EXPECT_NEAR(Objective(poses, graph.constraints, priors),
                  summary.final_cost, 1e-12 * (1.0 + summary.final_cost));
      if (reference_f < 0.0) reference_f = summary.final_cost;
      EXPECT_NEAR(summary.final_cost, reference_f, 1e-8 * reference_f);
    }
  }
}

TEST(SolverFixedTest, FixedVerticesKeepTheirInputPosesInEveryMethod2d) {
  const Graph2d graph = GtsamGraph2d();
  ExpectFixedHeld(graph, {1, 4}, false);
  ExpectFixedHeld(graph, {0, 2, 5, 2}, false);  // duplicates are one
  ExpectFixedHeld(graph, {3, 5}, true);         // priors on a fixed vertex
}

TEST(SolverFixedTest, FixedVerticesKeepTheirInputPosesInEveryMethod3d) {
  const Graph3d graph = GtsamGraph3d();
  ExpectFixedHeld(graph, {1, 4}, false);
  ExpectFixedHeld(graph, {0, 2, 5}, false);
  ExpectFixedHeld(graph, {0, 3}, true);
}

// A chain 0 - 1 - 2 - 3 - 4 with loop closures 0 -> 1 (parallel) and
// 3 -> 4, and a separate piece 10 - 11 - 12: FIX 2 and 11 hold the graph
// (disconnected as a whole) together through the ground, and split the chain
// into {0, 1} and {3, 4}; edges into and out of the fixed vertices, the
// edge 10 -> 12 over the fixed 11, and a self-loop on the fixed 2.
VectorOfConstraints SplitGraph3d() {
  const std::vector<std::pair<int, int>> edges = {
      {0, 1}, {1, 2}, {3, 2}, {3, 4}, {0, 1}, {4, 3}, {10, 11}, {12, 11},
      {10, 12}, {2, 2}};
  VectorOfConstraints constraints;
  int k = 0;
  for (const auto& [i, j] : edges) {
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    Eigen::Matrix<double, 6, 1> xi;
    for (int a = 0; a < 6; ++a) xi[a] = 0.3 * std::sin(0.7 * k + a) + (a == 0);
    c.t_be = ToPose3d(SE3<double>::Exp(xi));
    c.information.diagonal() << 10, 20, 30, 100, 200, 300;
    c.information(0, 4) = c.information(4, 0) = 5.0;
    constraints.push_back(c);
    ++k;
  }
  return constraints;
}

TEST(SolverFixedTest, FixedVerticesThatSplitTheGraph) {
  const VectorOfConstraints constraints = SplitGraph3d();
  MapOfPoses input;
  for (const int id : {0, 1, 2, 3, 4, 10, 11, 12}) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int a = 0; a < 6; ++a) xi[a] = std::cos(id + 2.0 * a);
    input[id] = ToPose3d(SE3<double>::Exp(xi));
  }
  double reference_f = -1.0;
  for (const Method method : kMethods) {
    SCOPED_TRACE(MethodToString(method));
    SolverOptions options = TightOptions(method);
    options.fixed_ids = {2, 11};
    MapOfPoses poses = input;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &poses, &summary))
        << summary.message;
    ASSERT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_EQ(summary.num_vertices, 8);
    EXPECT_EQ(summary.num_edges, 10);
    // Ground + 6 free vertices, 10 edges: nu = 10 - 7 + 1.
    EXPECT_EQ(summary.nu, 4);
    for (const int id : {2, 11}) {
      EXPECT_TRUE(BitwiseEqual(poses.at(id), input.at(id)));
    }
    if (reference_f < 0.0) reference_f = summary.final_cost;
    EXPECT_NEAR(summary.final_cost, reference_f, 1e-8 * reference_f);
  }
  // Without the FIX of 11 the piece 10 - 11 - 12 floats: rejected.
  SolverOptions options;
  options.fixed_ids = {2};
  MapOfPoses poses = input;
  SolverSummary summary;
  EXPECT_FALSE(Solve(options, constraints, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("neither a fixed vertex nor a prior"),
            std::string::npos)
      << summary.message;
}

TEST(SolverFixedTest, FixedAndPriorsTogetherAgreeAcrossMethods2d) {
  const Graph2d graph = GtsamGraph2d();
  ExpectFixedHeld(graph, {2}, true);
}

TEST(SolverFixedTest, RejectsFixedVertexWithoutPoseAndBadPriors) {
  const Graph2d graph = GtsamGraph2d();
  SolverOptions options;
  options.fixed_ids = {3};
  MapOfPoses2d poses;  // no pose for 3
  SolverSummary summary;
  EXPECT_FALSE(Solve(options, graph.constraints, graph.priors, &poses,
                     &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("fixed vertex 3"), std::string::npos)
      << summary.message;

  VectorOfPosePriors2d priors = graph.priors;
  priors[1].information(2, 2) = -1.0;
  EXPECT_FALSE(Solve(SolverOptions(), graph.constraints, priors, &poses,
                     &summary));
  EXPECT_NE(summary.message.find("prior 1 (on vertex 3)"), std::string::npos)
      << summary.message;
}

// Without FIX and priors nothing changes: the anchor holds.
TEST(SolverFixedTest, NoFixedNoPriorsKeepsTheAnchor) {
  const Graph2d graph = GtsamGraph2d();
  MapOfPoses2d with_overload, without;
  with_overload[0] = without[0] = Pose2d{1.0, 2.0, 0.3};
  SolverSummary a, b;
  ASSERT_TRUE(Solve(SolverOptions(), graph.constraints, VectorOfPosePriors2d(),
                    &with_overload, &a));
  ASSERT_TRUE(Solve(SolverOptions(), graph.constraints, &without, &b));
  EXPECT_EQ(a.final_cost, b.final_cost);
  EXPECT_TRUE(BitwiseEqual(with_overload.at(0), Pose2d{1.0, 2.0, 0.3}));
  EXPECT_EQ(a.num_priors, 0);
  EXPECT_EQ(a.nu, 3);
}

// Robust mode takes priors as loop closures: tested, not trusted.
TEST(SolverPriorsTest, RobustModeTestsPriorsLikeLoopClosures) {
  const Graph3d graph = GtsamGraph3d();
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis}) {
    SCOPED_TRACE(MethodToString(method));
    SolverOptions options = TightOptions(method);
    options.robust.enabled = true;
    options.fixed_ids = {1};
    MapOfPoses poses = graph.gtsam;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, graph.constraints, graph.priors, &poses,
                      &summary))
        << summary.message;
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
    EXPECT_EQ(summary.edge_decisions.size(),
              graph.constraints.size() + graph.priors.size());
    EXPECT_EQ(summary.num_priors, 3);
    EXPECT_EQ(summary.num_fixed_vertices, 1);
    EXPECT_TRUE(BitwiseEqual(poses.at(1), graph.gtsam.at(1)));
    EXPECT_NEAR(Objective(poses, graph.constraints, graph.priors),
                summary.final_cost, 1e-9 * (1.0 + summary.final_cost));
  }
}

// CB-MCB from the measurements and VB from odometry reach one f (returned).
template <typename Constraints, typename Priors, typename Poses>
double ExpectCbAndVbAgree(const Constraints& constraints, const Priors& priors,
                          const Poses& start) {
  double f[2] = {0.0, 0.0};
  int k = 0;
  for (const Method method :
       {Method::kCycleBasedMinimumBasis, Method::kVertexBased}) {
    SCOPED_TRACE(MethodToString(method));
    SolverOptions options;
    options.method = method;
    options.step_tolerance = 1e-8;
    options.constraint_tolerance = 1e-8;
    options.max_num_iterations = 100;
    Poses poses = start;
    SolverSummary summary;
    EXPECT_TRUE(Solve(options, constraints, priors, &poses, &summary))
        << summary.message;
    EXPECT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_EQ(summary.num_priors, static_cast<int>(priors.size()));
    f[k++] = summary.final_cost;
    RecordFinalCost(method, summary.final_cost);
  }
  EXPECT_NEAR(f[0], f[1], 1e-8 * f[1]);
  return f[0];
}

// Simulated GPS on a simulated graph.
template <typename Simulated, typename Poses>
void ExpectSameOptimumWithGps(int dimension, int num_poses) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = num_poses;
  simulation.cycle_ratio = 0.05;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  simulation.seed = 5;
  Simulated graph;
  std::string error;
  ASSERT_TRUE(Simulate(simulation, &graph, &error)) << error;
  GpsPriorOptions gps;
  gps.every = 25;
  gps.sigma = 0.5;
  gps.seed = 6;
  const auto priors = GpsPriors(graph.ground_truth, gps);
  ASSERT_EQ(static_cast<int>(priors.size()), (num_poses + 24) / 25);
  ExpectCbAndVbAgree(graph.constraints, priors, Poses());
}

TEST(SolverPriorsTest, SimulatedGpsPriorsSameOptimumCbAndVb2d) {
  ExpectSameOptimumWithGps<SimulatedGraph2d, MapOfPoses2d>(2, 1000);
}

TEST(SolverPriorsTest, SimulatedGpsPriorsSameOptimumCbAndVb3d) {
  ExpectSameOptimumWithGps<SimulatedGraph3d, MapOfPoses>(3, 500);
}

// A benchmark file with GPS priors of the simulate tool's code path, on its
// own VERTEX poses (where the odometry puts them: the priors disagree with
// the loop closures, so they matter): CB and VB reach one f.
TEST(SolverPriorsTest, IntelWithGpsPriorsSameOptimumCbVbAndGtsam) {
  CBPGO_REQUIRE_DATASET("intel.g2o");
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(testing::DatasetPath("intel.g2o"), &graph,
                              &error))
      << error;
  GpsPriorOptions gps;
  gps.every = 25;
  gps.sigma = 1.0;
  gps.seed = 14;
  const VectorOfPosePriors2d priors = GpsPriors(graph.poses, gps);
  // Above intel's f* = 45.004 of the edges alone: the priors pull. GTSAM's
  // optimum (BetweenFactor + PriorFactor, LM; our f on its poses:
  // test/gtsam_gps_dataset_reference.py) is the same.
  const double f = ExpectCbAndVbAgree(graph.constraints, priors, graph.poses);
  EXPECT_GT(f, 45.0);
  EXPECT_NEAR(f, 168.950510357, 1e-8 * 168.950510357);
}

}  // namespace
}  // namespace cbpgo
