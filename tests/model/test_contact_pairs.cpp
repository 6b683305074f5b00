// [[contact_pairs]] files (docs/fe-models.md "Contact on a meshed interface"): the
// node-to-surface CSV, whose second side is a point of a face of body b (its nodes and
// shape-function weights), assembles to the gap and force vectors computed here by hand,
// g = n . (u_a - sum_i w_i u_bi) and the forces on the b nodes with the same weights; the
// node-to-node CSV is its one-node case; the surface-to-surface CSV weights body a's side
// too, g = n . (sum_j wa_j u_aj - sum_i w_i u_bi); every malformed row is a ModelError
// naming the file, the line and the problem.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "whirl/model.hpp"
#include "whirl/sparse_system.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kNodes = 9;  // node 1 on body a, nodes 2-9 a face of body b; DOFs node.1-3 in node order
constexpr Eigen::Index kDofs = 3 * kNodes;
constexpr double kArea = 2.5e-4, kMu = 0.4, kK1 = 3.0e11, kK2 = 2.0e16, kK3 = 5.0e20;
// The sliding direction shares the normal's components: a point's force list sums both.
const Eigen::Vector3d kNormal(0.0, 0.6, 0.8), kSliding(0.6, 0.64, -0.48);
const std::vector<double> kWeights{0.1, 0.2, 0.3, 0.4};

/// A model of kNodes nodes (identity M and K, Matrix Market) with one [[contact_pairs]] file
/// whose text is `csv`, in a fresh folder.
class PairModel {
 public:
  explicit PairModel(const std::string& csv) {
    dir_ = fs::temp_directory_path() /
           ("whirl-test-pairs-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(counter_++));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "identity.mtx") << "%%MatrixMarket matrix coordinate real symmetric\n"
                                         << 3 * kNodes << ' ' << 3 * kNodes << ' ' << 3 * kNodes << '\n';
    std::ofstream mtx(dir_ / "identity.mtx", std::ios::app);
    for (int i = 1; i <= 3 * kNodes; ++i) mtx << i << ' ' << i << " 1.0\n";
    mtx.close();
    std::ofstream dofs(dir_ / "model.dof");
    for (int n = 1; n <= kNodes; ++n)
      for (int d = 1; d <= 3; ++d) dofs << n << '.' << d << '\n';
    dofs.close();
    std::ofstream(dir_ / "pairs.csv") << csv;
    std::ofstream(dir_ / "model.toml") << "[parameters]\nmu = " << kMu << "\nK1 = " << kK1 << "\nK2 = " << kK2
                                       << "\nK3 = " << kK3
                                       << "\n[matrices]\nformat = \"matrix-market\"\ndofs = \"model.dof\"\n"
                                          "mass = \"identity.mtx\"\nstiffness = \"identity.mtx\"\n"
                                          "[[contact_pairs]]\nname = \"pad-disc\"\nfile = \"pairs.csv\"\n"
                                          "law = [\"K1\", \"K2\", \"K3\"]\nfriction = \"mu\"\n";
  }
  ~PairModel() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  PairModel(const PairModel&) = delete;
  PairModel& operator=(const PairModel&) = delete;

  [[nodiscard]] whirl::Model load() const { return whirl::Model::from_file((dir_ / "model.toml").string()); }
  void rewrite(const std::string& csv) const { std::ofstream(dir_ / "pairs.csv", std::ios::binary) << csv; }

 private:
  static inline int counter_ = 0;
  fs::path dir_;
};

const char* kSurfaceHeader = "node_a,node_b1,w1,node_b2,w2,node_b3,w3,node_b4,w4,area,nx,ny,nz,tx,ty,tz\n";

/// The node-to-surface header of `slots` face nodes.
std::string surface_header(int slots) {
  std::string s = "node_a";
  for (int k = 1; k <= slots; ++k) s += ",node_b" + std::to_string(k) + ",w" + std::to_string(k);
  return s + ",area,nx,ny,nz,tx,ty,tz\n";
}
const char* kNodeHeader = "node_a,node_b,area,nx,ny,nz,tx,ty,tz\n";

std::string number(double x) {
  char s[32];
  std::snprintf(s, sizeof s, "%.17g", x);
  return s;
}

std::string geometry() {
  std::string s = number(kArea);
  for (const Eigen::Vector3d& v : {kNormal, kSliding})
    for (int d = 0; d < 3; ++d) s.append(",").append(number(v[d]));
  return s;
}

/// The surface row of node 1 against the face 2-5 with the weights `w` (slot nodes `b`).
std::string surface_row(const std::vector<long>& b = {2, 3, 4, 5},
                        const std::vector<std::string>& w = {"0.1", "0.2", "0.3", "0.4"}, const std::string& a = "1") {
  std::string s = a;
  for (std::size_t i = 0; i < b.size(); ++i) s.append(",").append(std::to_string(b[i])).append(",").append(w[i]);
  return s.append(",").append(geometry()).append("\n");
}

/// Row of DOF (node, direction).
Eigen::Index row(int node, int direction) { return 3 * (node - 1) + direction - 1; }

/// The hand computation: the gap vector a (n on node 1, -w_i n on node i + 2) and the force
/// vector b = -a + mu (t on node 1, -w_i t on node i + 2), dense.
void hand_vectors(Eigen::VectorXd& a, Eigen::VectorXd& b, const std::vector<double>& weights = kWeights) {
  a = Eigen::VectorXd::Zero(kDofs);
  Eigen::VectorXd t = Eigen::VectorXd::Zero(kDofs);
  for (int d = 0; d < 3; ++d) {
    a[row(1, d + 1)] = kNormal[d];
    t[row(1, d + 1)] = kSliding[d];
    for (std::size_t i = 0; i < weights.size(); ++i) {
      a[row(static_cast<int>(i) + 2, d + 1)] = -weights[i] * kNormal[d];
      t[row(static_cast<int>(i) + 2, d + 1)] = -weights[i] * kSliding[d];
    }
  }
  b = -a + kMu * t;
}

Eigen::VectorXd dense(const whirl::SparseVector& v, Eigen::Index n) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  for (const auto& [i, x] : v) out[i] += x;
  return out;
}

double law(double g) { return kK1 * g + kK2 * g * g + kK3 * g * g * g; }
double slope(double g) { return kK1 + 2 * kK2 * g + 3 * kK3 * g * g; }

TEST(SurfacePairs, AssembleToTheHandComputedGapForceAndTangent) {
  const PairModel files(std::string(kSurfaceHeader) + "# one node of the pad on a disc face\n" + surface_row());
  const whirl::Model model = files.load();
  const whirl::SparseSystem s = model.assemble_sparse();
  Eigen::VectorXd a, b;
  hand_vectors(a, b);
  ASSERT_EQ(s.elements.size(), 1u);
  ASSERT_EQ(s.elements[0].points.size(), 1u);
  const whirl::ForcePoint& p = s.elements[0].points[0];
  EXPECT_EQ(p.weight, kArea);
  EXPECT_LE((dense(p.a, kDofs) - a).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((dense(p.b, kDofs) - b).cwiseAbs().maxCoeff(), 1e-15);

  // A displacement of a few micrometres: the gap, the force and the tangent stiffness.
  Eigen::VectorXd q(kDofs);
  for (Eigen::Index i = 0; i < kDofs; ++i) q[i] = 1e-6 * std::sin(1.0 + 2.3 * static_cast<double>(i));
  const double g = a.dot(q);
  ASSERT_GT(std::abs(g), 1e-7);
  const Eigen::VectorXd f = s.nonlinear_force(q), want = kArea * law(g) * b;
  EXPECT_LE((f - want).cwiseAbs().maxCoeff(), 1e-12 * want.cwiseAbs().maxCoeff());
  const Eigen::MatrixXd Kt = Eigen::MatrixXd(s.tangent_stiffness(q));
  const Eigen::MatrixXd Kt_hand = Eigen::MatrixXd::Identity(kDofs, kDofs) - kArea * slope(g) * b * a.transpose();
  EXPECT_LE((Kt - Kt_hand).cwiseAbs().maxCoeff(), 1e-12 * Kt_hand.cwiseAbs().maxCoeff());
  // the same on the dense path
  const whirl::MechanicalSystem m = model.assemble();
  EXPECT_LE((m.tangent_stiffness(q) - Kt_hand).cwiseAbs().maxCoeff(), 1e-12 * Kt_hand.cwiseAbs().maxCoeff());
}

TEST(SurfacePairs, ARigidTranslationOfBodyBChangesTheGapByNDotD) {
  const PairModel files(std::string(kSurfaceHeader) + surface_row());
  const whirl::SparseSystem s = files.load().assemble_sparse();
  const Eigen::VectorXd a = dense(s.elements[0].points[0].a, kDofs);
  const Eigen::Vector3d d(0.3, -1.1, 0.7);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kDofs);
  for (int n = 2; n <= kNodes; ++n)
    for (int k = 0; k < 3; ++k) q[row(n, k + 1)] = d[k];
  EXPECT_NEAR(a.dot(q), -kNormal.dot(d), 1e-15);
}

TEST(SurfacePairs, OneNodeOfWeightOneIsTheNodeToNodePair) {
  const PairModel surface(std::string(kSurfaceHeader) + surface_row({3, 0, 0, 0}, {"1", "0", "0", "0"}));
  const PairModel node(std::string(kNodeHeader) + "1,3," + geometry() + "\n");
  const whirl::SparseSystem s = surface.load().assemble_sparse(), n = node.load().assemble_sparse();
  const auto& ps = s.elements[0].points[0];
  const auto& pn = n.elements[0].points[0];
  EXPECT_EQ(ps.weight, pn.weight);
  EXPECT_EQ(dense(ps.a, kDofs), dense(pn.a, kDofs));
  EXPECT_EQ(dense(ps.b, kDofs), dense(pn.b, kDofs));
  // and so is the header of one slot
  const PairModel one(surface_header(1) + "1,3,1," + geometry() + "\n");
  const whirl::SparseSystem s1 = one.load().assemble_sparse();
  const auto& p1 = s1.elements[0].points[0];
  EXPECT_EQ(dense(p1.a, kDofs), dense(pn.a, kDofs));
  EXPECT_EQ(dense(p1.b, kDofs), dense(pn.b, kDofs));
}

/// The shape functions of the 8-node serendipity quadrilateral at (xi, eta): corners
/// (-1,-1), (1,-1), (1,1), (-1,1), then the mid-sides of the edges 1-2, 2-3, 3-4, 4-1.
std::vector<double> serendipity(double xi, double eta) {
  const double c[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, m[4][2] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
  std::vector<double> n;
  for (const auto& v : c) n.push_back(0.25 * (1 + xi * v[0]) * (1 + eta * v[1]) * (xi * v[0] + eta * v[1] - 1));
  for (const auto& v : m)
    n.push_back(v[0] == 0 ? 0.5 * (1 - xi * xi) * (1 + eta * v[1]) : 0.5 * (1 + xi * v[0]) * (1 - eta * eta));
  return n;
}

TEST(SurfacePairs, AQuadraticFaceOfEightNodesAssemblesWithItsShapeFunctions) {
  // A point of a C3D20's face: the serendipity weights, some of them negative, sum to 1.
  const std::vector<double> w = serendipity(0.3, -0.6);
  std::vector<std::string> cells;
  for (const double x : w) cells.push_back(number(x));
  ASSERT_LT(*std::min_element(w.begin(), w.end()), -0.1);
  const PairModel files(surface_header(8) + surface_row({2, 3, 4, 5, 6, 7, 8, 9}, cells));
  const whirl::SparseSystem s = files.load().assemble_sparse();
  Eigen::VectorXd a, b;
  hand_vectors(a, b, w);
  const whirl::ForcePoint& p = s.elements[0].points[0];
  EXPECT_LE((dense(p.a, kDofs) - a).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((dense(p.b, kDofs) - b).cwiseAbs().maxCoeff(), 1e-15);
  // the weights sum to 1, so a rigid translation d of body b changes the gap by -n . d
  const Eigen::Vector3d d(0.3, -1.1, 0.7);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kDofs);
  for (int n = 2; n <= kNodes; ++n)
    for (int k = 0; k < 3; ++k) q[row(n, k + 1)] = d[k];
  EXPECT_NEAR(dense(p.a, kDofs).dot(q), -kNormal.dot(d), 1e-15);
}

/// Loading the model with `csv` throws a ModelError with every fragment.
void expect_csv_error(const std::string& csv, std::initializer_list<std::string> fragments) {
  const PairModel files(csv);
  try {
    (void)files.load();
    ADD_FAILURE() << "accepted: " << csv;
  } catch (const whirl::ModelError& e) {
    const std::string what = e.what();
    for (const auto& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

/// The surface-to-surface header: `a` slots on body a, `b` on body b.
std::string two_sided_header(int a, int b) {
  std::string s;
  for (int k = 1; k <= a; ++k) s += (k > 1 ? ",node_a" : "node_a") + std::to_string(k) + ",wa" + std::to_string(k);
  for (int k = 1; k <= b; ++k) s += ",node_b" + std::to_string(k) + ",wb" + std::to_string(k);
  return s + ",area,nx,ny,nz,tx,ty,tz\n";
}

TEST(SurfaceToSurfacePairs, BothSidesAssembleWithTheirWeights) {
  // A quadrature point of a face of body a (nodes 1 and 9, weights 0.7 and 0.3) against a
  // point of b's face 2-5: g = n . (0.7 u_1 + 0.3 u_9 - sum_i w_i u_bi), the forces on a
  // spread with a's weights.
  const PairModel files(two_sided_header(2, 4) + "1,0.7,9,0.3,2,0.1,3,0.2,4,0.3,5,0.4," + geometry() + "\n");
  const whirl::SparseSystem s = files.load().assemble_sparse();
  Eigen::VectorXd a = Eigen::VectorXd::Zero(kDofs), t = Eigen::VectorXd::Zero(kDofs);
  const std::vector<std::pair<int, double>> nodes{{1, 0.7}, {9, 0.3}, {2, -0.1}, {3, -0.2}, {4, -0.3}, {5, -0.4}};
  for (const auto& [node, w] : nodes)
    for (int d = 0; d < 3; ++d) {
      a[row(node, d + 1)] = w * kNormal[d];
      t[row(node, d + 1)] = w * kSliding[d];
    }
  ASSERT_EQ(s.elements[0].points.size(), 1u);
  const whirl::ForcePoint& p = s.elements[0].points[0];
  EXPECT_EQ(p.weight, kArea);
  EXPECT_LE((dense(p.a, kDofs) - a).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE((dense(p.b, kDofs) - (-a + kMu * t)).cwiseAbs().maxCoeff(), 1e-15);
  // a rigid translation of body a (nodes 1 and 9) changes the gap by n . d, of both by nothing
  const Eigen::Vector3d d(0.3, -1.1, 0.7);
  Eigen::VectorXd qa = Eigen::VectorXd::Zero(kDofs), q = Eigen::VectorXd::Zero(kDofs);
  for (int n = 1; n <= kNodes; ++n)
    for (int k = 0; k < 3; ++k) {
      if (n == 1 || n == 9) qa[row(n, k + 1)] = d[k];
      q[row(n, k + 1)] = d[k];
    }
  EXPECT_NEAR(dense(p.a, kDofs).dot(qa), kNormal.dot(d), 1e-15);
  EXPECT_NEAR(dense(p.a, kDofs).dot(q), 0.0, 1e-15);
}

TEST(SurfaceToSurfacePairs, OneSlotOfWeightOneOnEachSideIsTheNodeToNodePair) {
  const PairModel two(two_sided_header(1, 1) + "1,1,3,1," + geometry() + "\n");
  const PairModel node(std::string(kNodeHeader) + "1,3," + geometry() + "\n");
  const whirl::SparseSystem s2 = two.load().assemble_sparse(), sn = node.load().assemble_sparse();
  const auto& p2 = s2.elements[0].points[0];
  const auto& pn = sn.elements[0].points[0];
  EXPECT_EQ(dense(p2.a, kDofs), dense(pn.a, kDofs));
  EXPECT_EQ(dense(p2.b, kDofs), dense(pn.b, kDofs));
}

TEST(SurfaceToSurfacePairs, MalformedRowsAreErrorsNamingTheProblem) {
  const std::string h = two_sided_header(2, 2);
  const std::string g = "," + geometry() + "\n";
  expect_csv_error(h + "1,0.7,9,0.2,2,0.5,3,0.5" + g, {"pairs.csv:2", "weights of body a must sum to 1", "0.8999"});
  expect_csv_error(h + "1,0.7,9,0.3,2,0.5,3,0.6" + g, {"pairs.csv:2", "weights of body b must sum to 1"});
  expect_csv_error(h + "1,1.5,9,-0.5,2,0.5,3,0.5" + g, {"pairs.csv:2", "weight wa1 ('1.5') is outside [-0.25, 1]"});
  expect_csv_error(h + "1,0.5,9,0.5,2,1.3,3,-0.3" + g, {"pairs.csv:2", "weight wb1 ('1.3') is outside"});
  expect_csv_error(h + "1,0.5,9,0.5,2,0.5,3,-0.3" + g, {"pairs.csv:2", "weight wb2 ('-0.3') is outside"});
  expect_csv_error(h + "1,0.5,9,0.5,9,0.5,3,0.5" + g, {"pairs.csv:2", "node 9 appears twice"});
  expect_csv_error(h + "0,0,0,0,2,0.5,3,0.5" + g, {"pairs.csv:2", "no node on body a"});
  expect_csv_error(h + "1,1,0,0,0,0,0,0" + g, {"pairs.csv:2", "no node on body b"});
  expect_csv_error(h + "1,0.5,9,0.5,2,1" + g, {"pairs.csv:2", "expected 15 comma-separated values, got 13"});
  for (const std::string header : {"node_a1,wa1,node_b1,w1,area,nx,ny,nz,tx,ty,tz\n",
                                   "node_a1,wa1,node_a3,wa3,node_b1,wb1,area,nx,ny,nz,tx,ty,tz\n",
                                   "node_a1,wa1,area,nx,ny,nz,tx,ty,tz\n", "node_a1,wa1,node_b,area,nx,ny,nz,tx,ty,tz\n"})
    expect_csv_error(header + "1,1,3,1" + g, {"pairs.csv:1", "node_a1,wa1,...,node_aJ,waJ,node_b1,wb1"});
}


TEST(SurfacePairs, EveryMalformedRowIsAnErrorNamingFileAndLine) {
  const std::string h = kSurfaceHeader;
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"nan", "0.2", "0.3", "0.5"}),
                   {"pairs.csv:2", "value 3 ('nan') is not a finite number"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"inf", "0.2", "0.3", "0.5"}), {"pairs.csv:2", "not a finite number"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"1.5", "-0.5", "0", "0"}), {"pairs.csv:2", "weight w1 ('1.5') is outside [-0.25, 1]"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"0.5", "0.6", "-0.3", "0.2"}),
                   {"pairs.csv:2", "weight w3 ('-0.3') is outside [-0.25, 1]"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"0.1", "0.2", "0.3", "0.3"}), {"pairs.csv:2", "must sum to 1 (to 1e-9), they sum to 0.9"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"0.1", "0.2", "0.3", "0.400001"}), {"pairs.csv:2", "sum to 1"});
  expect_csv_error(h + surface_row() + surface_row({2, 3, 4, 5}, {"0.1", "0.2", "0.3", "0.4"}, "1.5"),
                   {"pairs.csv:3", "positive integers"});
  expect_csv_error(h + surface_row({2, -3, 4, 5}), {"pairs.csv:2", "positive integers"});
  expect_csv_error(h + surface_row({2, 3, 4, 5}, {"0.1", "0.2", "0.3", "0.4"}, "0"), {"pairs.csv:2", "positive integers"});
  expect_csv_error(h + surface_row({2, 3, 2, 5}), {"pairs.csv:2", "node 2 appears twice"});
  expect_csv_error(h + surface_row({2, 3, 4, 1}), {"pairs.csv:2", "node 1 appears twice"});
  expect_csv_error(h + surface_row({2, 3, 4, 0}), {"pairs.csv:2", "unused slot (node 0) must have weight 0"});
  expect_csv_error(h + surface_row({0, 0, 0, 0}, {"0", "0", "0", "0"}), {"pairs.csv:2", "no node on body b"});
  expect_csv_error(h + "1,2,1,3,0,4,0,5,0\n", {"pairs.csv:2", "expected 16 comma-separated values, got 9"});
  expect_csv_error(std::string(kNodeHeader) + "1,1," + geometry() + "\n", {"pairs.csv:2", "node 1 appears twice"});
  expect_csv_error(std::string(kNodeHeader) + surface_row(), {"pairs.csv:2", "expected 9 comma-separated values, got 16"});
  // node 10 has no DOF in the DOF file: a pair whose nodes have none at all is an error
  expect_csv_error(std::string(kNodeHeader) + "10,11," + geometry() + "\n", {"pairs.csv:2", "(10, 11)", "no DOF"});
  expect_csv_error(surface_header(6) + surface_row(), {"pairs.csv:2", "expected 20 comma-separated values, got 16"});
  for (const std::string header : {"node_a,node_b1,w2,area,nx,ny,nz,tx,ty,tz\n", "node_a,node_b1,w1,node_b2,area,nx,ny,nz,tx,ty,tz\n",
                                   "node_a,area,nx,ny,nz,tx,ty,tz\n", "\n", ""})
    expect_csv_error(header + surface_row(), {"pairs.csv:1", "node_a,node_b,area,nx,ny,nz,tx,ty,tz",
                                              "node_a,node_b1,w1,node_b2,w2,node_b3,w3,node_b4,w4,area,nx,ny,nz,tx,ty,tz"});
}

TEST(SurfacePairs, WeightsWithinTheToleranceAreAccepted) {
  // -1e-10 and a sum 1 + 5e-10: inside the 1e-9 the reader allows (round-off of a projection)
  const PairModel files(std::string(kSurfaceHeader) + surface_row({2, 3, 4, 5}, {"-1e-10", "0.5", "0.5", "6e-10"}));
  const whirl::SparseSystem s = files.load().assemble_sparse();
  EXPECT_NEAR(dense(s.elements[0].points[0].a, kDofs)[row(2, 3)], 1e-10 * kNormal[2], 1e-25);
}

TEST(SurfacePairs, MutatedFilesLoadOrEndInACleanError) {
  // The model reader's fuzzer sees only the model text, not the files it names: seeded
  // mutations of a valid CSV of each header here, each either read or a ModelError (an
  // input error) whose message names the file, never another exception or a crash.
  std::string valid = kSurfaceHeader, node_valid = kNodeHeader;
  valid.append(surface_row()).append(surface_row({5, 4, 0, 0}, {"0.25", "0.75", "0", "0"})).append("# a comment\n");
  valid.append(surface_row({2, 3, 4, 5}, {"1", "0", "0", "0"}));
  for (const char* nodes : {"1,2,", "3,4,"}) node_valid.append(nodes).append(geometry()).append("\n");
  const std::string two_valid = two_sided_header(2, 2) + "1,0.7,9,0.3,2,0.5,3,0.5," + geometry() + "\n";
  const PairModel files(valid);
  std::mt19937 rng(20261224);
  const std::string alphabet = "0123456789,.-+eEnaif \t\r\n#x";
  int read = 0, refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text = trial % 3 == 0 ? valid : trial % 3 == 1 ? node_valid : two_valid;
    for (int k = 0, edits = 1 + static_cast<int>(rng() % 4); k < edits; ++k) {
      const std::size_t at = rng() % text.size();
      const char c = rng() % 8 ? alphabet[rng() % alphabet.size()] : static_cast<char>(rng() % 256);
      switch (rng() % 3) {
        case 0: text[at] = c; break;
        case 1: text.erase(at, 1 + rng() % 3); break;
        default: text.insert(at, 1, c);
      }
      if (text.empty()) text.push_back(',');
    }
    files.rewrite(text);
    try {
      const whirl::Model model = files.load();
      (void)model.assemble_sparse();
      ++read;
    } catch (const std::exception& e) {
      ASSERT_TRUE(whirl::is_input_error(e)) << "not an input error: " << e.what() << "\non:\n" << text;
      EXPECT_NE(std::string(e.what()).find("pairs.csv"), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(read, 0);
  EXPECT_GT(refused, 200);
}

}  // namespace
