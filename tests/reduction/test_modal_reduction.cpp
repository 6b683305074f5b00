// The modal reduction of a sparse model (docs/fe-models.md "Reduction"), against a dense
// reference: on a chain of 40 three-DOF nodes with a consistent (non-diagonal) mass and 40
// contact pairs, the basis is M-orthonormal, spans the lowest normal modes of (K_s, M) from
// Eigen's dense generalised eigen-solver and every pair's static residual mode K_s^-1 b, and
// drops a candidate that lies in the span of the others: a duplicated pair, whose residual
// mode is another's, in the second block of the Gram-Schmidt (32 candidates a block).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <string>

#include "whirl/modal_reduction.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_system.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kNodes = 40, kN = 3 * kNodes, kModes = 10;

/// Writes the chain model to a fresh folder: K a spring chain along each direction with a
/// spring to ground at every node, M the consistent mass of the chain's bars, contact pairs
/// between node k and node k + 1 (k = 1..39) and a copy of the first pair.
fs::path write_chain() {
  const fs::path dir = fs::temp_directory_path() / "whirl-test-modal-reduction";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream k(dir / "k.mtx"), m(dir / "m.mtx"), dofs(dir / "chain.dof"), pairs(dir / "pairs.csv");
  k << "%%MatrixMarket matrix coordinate real symmetric\n" << kN << ' ' << kN << ' ' << 2 * kN - 3 << '\n';
  m << "%%MatrixMarket matrix coordinate real symmetric\n" << kN << ' ' << kN << ' ' << 2 * kN - 3 << '\n';
  for (int i = 1; i <= kN; ++i) {
    const double spring = 1e7 * (1.0 + 0.3 * (i % 7));
    k << i << ' ' << i << ' ' << 2.5 * spring << '\n';
    m << i << ' ' << i << ' ' << 4.0 / 6.0 << '\n';
    if (i + 3 <= kN) {
      k << i + 3 << ' ' << i << ' ' << -spring << '\n';
      m << i + 3 << ' ' << i << ' ' << 1.0 / 6.0 << '\n';
    }
  }
  for (int n = 1; n <= kNodes; ++n)
    for (int d = 1; d <= 3; ++d) dofs << n << '.' << d << '\n';
  pairs << "node_a,node_b,area,nx,ny,nz,tx,ty,tz\n";
  for (int a = 1; a < kNodes; ++a) pairs << a << ',' << a + 1 << ",1e-4,0,0.6,0.8,1,0,0\n";
  pairs << "1,2,1e-4,0,0.6,0.8,1,0,0\n";
  std::ofstream(dir / "model.toml") << "[parameters]\nmu = 0.3\nK1 = 1e11\nK2 = 0\nK3 = 1e20\n"
                                       "[matrices]\nformat = \"matrix-market\"\ndofs = \"chain.dof\"\n"
                                       "mass = \"m.mtx\"\nstiffness = \"k.mtx\"\n"
                                       "[[contact_pairs]]\nname = \"chain\"\nfile = \"pairs.csv\"\n"
                                       "law = [\"K1\", \"K2\", \"K3\"]\nfriction = \"mu\"\n";
  return dir;
}

/// |x - T T^T M x|_M / |x|_M: the part of x outside the span of the M-orthonormal T.
double outside(const Eigen::MatrixXd& T, const Eigen::MatrixXd& M, const Eigen::VectorXd& x) {
  const Eigen::VectorXd r = x - T * (T.transpose() * (M * x));
  return std::sqrt(r.dot(M * r) / x.dot(M * x));
}

TEST(ModalReduction, SpansTheDenseModesAndTheResidualModesAndDropsADependentOne) {
  const whirl::Model model = whirl::Model::from_file((write_chain() / "model.toml").string());
  whirl::ReductionOptions options;
  options.modes = kModes;
  options.static_modes = true;
  const whirl::Reduction r = whirl::reduce(model, options);
  const whirl::SparseSystem s = model.assemble_sparse();
  const Eigen::MatrixXd M(s.mass), Kt(s.tangent_stiffness(r.equilibrium));
  const Eigen::MatrixXd Ks = 0.5 * (Kt + Kt.transpose());
  const Eigen::MatrixXd& T = r.basis;

  // No load: q0 = 0, and the static shape is no candidate; 40 pairs, one a copy.
  ASSERT_EQ(r.equilibrium.norm(), 0.0);
  EXPECT_EQ(r.modes, kModes);
  EXPECT_EQ(r.static_modes, kNodes - 1);
  ASSERT_EQ(r.size(), kModes + kNodes - 1);
  EXPECT_LE((T.transpose() * M * T - Eigen::MatrixXd::Identity(r.size(), r.size())).cwiseAbs().maxCoeff(), 1e-12);

  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(Ks, M);
  for (int k = 0; k < kModes; ++k) {
    EXPECT_NEAR(r.mode_frequencies_hz[static_cast<std::size_t>(k)], std::sqrt(dense.eigenvalues()[k]) / (2.0 * M_PI),
                1e-9 * r.mode_frequencies_hz[static_cast<std::size_t>(k)]);
    EXPECT_LE(outside(T, M, dense.eigenvectors().col(k)), 1e-9) << "mode " << k;
  }
  const Eigen::LLT<Eigen::MatrixXd> factor(Ks);
  for (const auto& el : s.elements)
    for (const auto& p : el.points) {
      Eigen::VectorXd b = Eigen::VectorXd::Zero(kN);
      for (const auto& [i, v] : p.b) b[i] += v;
      EXPECT_LE(outside(T, M, factor.solve(b)), 1e-9);
    }
}

}  // namespace
