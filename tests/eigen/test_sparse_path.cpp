// The sparse path (docs/fe-models.md "Sparse path") against the dense one on the bundled
// 15-DOF brake: the same equilibrium (UMFPACK against a dense LU), the same eigenvalues
// (shift-invert Arnoldi against the balanced QR of the state matrix) and the same Hopf
// point (followed pair against the dense search), to the issue's tolerances.

#include <gtest/gtest.h>

#include <complex>
#include <cstdlib>
#include <regex>
#include <string>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/heap.hpp"
#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/sparse_system.hpp"

namespace {

whirl::Model brake() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
}

TEST(SparsePath, EquilibriumEqualsDense) {
  const whirl::Model model = brake();
  const auto dense = whirl::solve_equilibrium(model.assemble());
  const auto sparse = whirl::solve_equilibrium(model.assemble_sparse());
  ASSERT_TRUE(dense.ok() && sparse.ok()) << sparse.message;
  EXPECT_LE((sparse.q - dense.q).norm(), 1e-12 * dense.q.norm());
}

// After a full Newton step the sparse path takes chord steps on its LU while they contract
// fourfold (docs/method.md section 2): fewer factorisations than the dense path's Newton for
// the same equilibrium, at the same residual tolerance.
TEST(SparsePath, ChordStepsReplaceNewtonsLastFactorisations) {
  const whirl::Model model = brake();
  const whirl::SparseSystem s = model.assemble_sparse();
  const auto dense = whirl::solve_equilibrium(model.assemble());
  const auto sparse = whirl::solve_equilibrium(s);
  ASSERT_TRUE(dense.ok() && sparse.ok()) << sparse.message;
  EXPECT_EQ(dense.chord_steps, 0);
  EXPECT_GT(sparse.chord_steps, 0);
  EXPECT_LT(sparse.iterations, dense.iterations);
  EXPECT_LE(sparse.residual_norm, 1e-10 * s.load.norm());
  EXPECT_LE((sparse.q - dense.q).norm(), 1e-12 * dense.q.norm());
}

// A kept tangent LU (EquilibriumOptions::tangent): the next equilibrium, at a nearby value,
// is reached by chord steps on it, with no LU of its own, and equals a fresh solve; from far
// off (another pressure, a zero guess), Newton finishes as without it.
TEST(SparsePath, EquilibriumFromAKeptTangentEqualsAFreshSolve) {
  whirl::Model model = brake();
  whirl::EquilibriumOptions kept;
  kept.tangent = whirl::make_sparse_tangent_lu();
  const auto first = whirl::solve_equilibrium(model.assemble_sparse(), kept);
  ASSERT_TRUE(first.ok()) << first.message;
  model.set("mu", model.parameter("mu") * (1.0 + 1e-4));
  const whirl::SparseSystem near = model.assemble_sparse();
  kept.initial_guess = first.q;
  const auto chord = whirl::solve_equilibrium(near, kept);
  const auto fresh = whirl::solve_equilibrium(near);
  ASSERT_TRUE(chord.ok() && fresh.ok()) << chord.message;
  EXPECT_EQ(chord.iterations, 0);  // no Newton step: the chord steps converged
  EXPECT_GT(fresh.iterations, 0);
  EXPECT_LE((chord.q - fresh.q).norm(), 1e-12 * fresh.q.norm());
  EXPECT_LE(near.static_residual(chord.q).norm(), 1e-10 * near.static_residual(Eigen::VectorXd::Zero(near.size())).norm());
  model.set("P", 2.0 * model.parameter("P"));
  const whirl::SparseSystem far = model.assemble_sparse();
  kept.initial_guess.reset();
  const auto newton = whirl::solve_equilibrium(far, kept);
  const auto reference = whirl::solve_equilibrium(far);
  ASSERT_TRUE(newton.ok()) << newton.message;
  EXPECT_LE((newton.q - reference.q).norm(), 1e-12 * reference.q.norm());
}

// The sparse LUs' memory is reused: a block of an LU's size is not a fresh mapping. (The
// setting once sat behind an #ifdef __GLIBC__ that no header had defined yet: a no-op.)
TEST(SparsePath, LargeBlocksStayInTheHeap) {
#ifdef __GLIBC__
  whirl::keep_large_blocks_in_heap();
  const std::size_t mapped = mallinfo2().hblks;
  void* block = std::malloc(std::size_t{64} << 20);
  const std::size_t after = mallinfo2().hblks;
  std::free(block);
  ASSERT_NE(block, nullptr);
  EXPECT_EQ(after, mapped);
#else
  GTEST_SKIP() << "glibc's allocator only";
#endif
}

/// The sparse band of the brake at mu = 0.45 (above the Hopf point: one unstable pair) over
/// all its modes holds the dense path's eigenvalues.
void expect_band_equals_dense(whirl::BandOptions band, const std::string& method) {
  whirl::Model model = brake();
  model.set("mu", 0.45);
  const whirl::StabilityResult dense = whirl::analyse_stability(model);
  double top = 0.0;
  for (const auto& m : dense.modes) top = std::max(top, m.frequency_hz);
  band.max_hz = 1.01 * top;
  const whirl::StabilityResult sparse = whirl::analyse_stability_sparse(model, band);
  ASSERT_EQ(sparse.status, whirl::Status::Converged) << sparse.message;
  EXPECT_NE(sparse.message.find(method), std::string::npos) << sparse.message;
  EXPECT_EQ(sparse.unstable_modes, dense.unstable_modes);
  for (const auto& d : dense.modes) {
    if (d.eigenvalue.imag() <= 0.0) continue;  // the band holds the oscillating modes
    double best = 1e300;
    for (const auto& s : sparse.modes) best = std::min(best, std::abs(s.eigenvalue - d.eigenvalue));
    // 1e-8: the balanced QR's own error on the stiff 6 kHz modes is ~6e-9 relative (the
    // Newton-refined sparse value has a residual at round-off).
    EXPECT_LE(best, 1e-8 * std::abs(d.eigenvalue)) << "mode at " << d.frequency_hz << " Hz not found";
  }
  EXPECT_NEAR(sparse.max_real_part, dense.max_real_part, 1e-9 * std::abs(dense.modes[dense.least_stable].eigenvalue));
}

// Six shifts of 6 eigenvalues (doubled up to 24 < 2n - 3): Arnoldi, the lowest shift real.
TEST(SparsePath, BandEigenvaluesEqualDense) {
  whirl::BandOptions band;
  band.shifts = 6;
  band.modes_per_shift = 6;
  expect_band_equals_dense(band, "6 shift(s) of shift-invert Arnoldi");
}

// One shift of 48 (the defaults) on 15 DOFs: more than the 2n - 3 = 27 eigenvalues Arnoldi
// can return, so the band takes every eigenvalue of the dense first-order form. (It once
// called a shift complete there: one shift missed the 6 kHz modes and said the band was
// converged.)
TEST(SparsePath, ASmallModelsBandIsEveryEigenvalue) {
  expect_band_equals_dense(whirl::BandOptions{}, "dense QR of the 30-state first-order form");
}

/// The band 0-2000 Hz of the brake at mu = 0.45 (one unstable pair) by two shifts, each
/// starting from `modes_per_shift` eigenvalues.
whirl::StabilityResult two_shift_band(int modes_per_shift, whirl::BandOptions& band) {
  whirl::Model model = brake();
  model.set("mu", 0.45);
  band.max_hz = 2000.0;
  band.shifts = 2;
  band.modes_per_shift = modes_per_shift;
  return whirl::analyse_stability_sparse(model, band);
}

// A shift whose Arnoldi is asked again for more eigenvalues (modes_per_shift doubled until
// its share of the band is covered) keeps its LU: one sparse LU per shift. The message's
// count is the pencil's own count of factorisations.
TEST(SparsePath, BandFactorisesOncePerShift) {
  whirl::BandOptions band;
  const whirl::StabilityResult sparse = two_shift_band(3, band);  // too few for a shift's share: doubled
  ASSERT_EQ(sparse.status, whirl::Status::Converged) << sparse.message;
  EXPECT_EQ(sparse.unstable_modes, 1);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(sparse.message, m, std::regex(R"((\d+) sparse LUs and (\d+) solves)"))) << sparse.message;
  EXPECT_EQ(std::stoi(m[1]), band.shifts) << sparse.message;
}

// A shift that cannot cover its share of the band even with 8 modes_per_shift eigenvalues
// may have missed one: at mu = 0.45 (one unstable pair, BandEigenvaluesEqualDense) two
// shifts of at most 8 miss it. The band is then not "stable": its status says it is incomplete.
TEST(SparsePath, AnUncoveredBandIsNotConverged) {
  whirl::BandOptions band;
  const whirl::StabilityResult sparse = two_shift_band(1, band);
  EXPECT_EQ(sparse.status, whirl::Status::MaxIterations);
  EXPECT_NE(sparse.message.find("did not cover their share of the band"), std::string::npos) << sparse.message;
}

/// The followed pair of the Hopf search: the least stable band eigenpair at mu = 0.45 as the
/// guess at `mu`, refined on the sparse pencil there, and the dense eigenvalue nearest it.
struct Followed {
  whirl::QuadraticEigenpair pair;
  std::complex<double> dense;
};

/// The least stable band eigenpair at `mu` (0-2000 Hz): the followed pairs' start.
whirl::Mode band_start(double mu) {
  whirl::Model model = brake();
  model.set("mu", mu);
  whirl::BandOptions band;
  band.max_hz = 2000.0;
  const whirl::StabilityResult at = whirl::analyse_stability_sparse(model, band);
  return at.modes[at.least_stable];
}

Followed follow_to(double mu, double guess_shift) {
  whirl::Model model = brake();
  const whirl::Mode start = band_start(0.45);
  model.set("mu", mu);
  const whirl::SparseSystem system = model.assemble_sparse();
  const auto eq = whirl::solve_equilibrium(system);
  Followed out;
  out.pair = whirl::refine_quadratic_eigenpair(system, system.tangent_stiffness(eq.q), start.eigenvalue * guess_shift,
                                               start.state_vector.head(system.size()));
  const whirl::StabilityResult dense = whirl::analyse_stability(model);
  double best = 1e300;
  for (const auto& m : dense.modes)
    if (std::abs(m.eigenvalue - out.pair.value) < best) best = std::abs(m.eigenvalue - out.pair.value), out.dense = m.eigenvalue;
  return out;
}

// From the pair at a nearby parameter (the Hopf search's steps), residual inverse iteration
// on one LU gives the eigenvalue of the dense QR; from a poor guess (2 % off) it stalls and
// Newton finishes, with an LU per step, to the same accuracy.
TEST(SparsePath, FollowedPairTakesOneLuFromANearbyGuess) {
  const Followed near = follow_to(0.451, 1.0);
  ASSERT_TRUE(near.pair.converged);
  EXPECT_EQ(near.pair.factorisations, 1);
  EXPECT_LE(std::abs(near.pair.value - near.dense), 1e-9 * std::abs(near.dense));
  EXPECT_LE(near.pair.residual, 1e-12);
  const Followed poor = follow_to(0.451, 1.02);
  ASSERT_TRUE(poor.pair.converged);
  EXPECT_GT(poor.pair.factorisations, 1);
  EXPECT_LE(std::abs(poor.pair.value - near.pair.value), 1e-11 * std::abs(near.dense));
}

// The left eigenvector from the adjoint solves on the pair's last LU: Q(lambda)^H w = 0 with
// the dense matrices, to round-off, and w^H Q'(lambda) u = 1.
TEST(SparsePath, FollowedPairsLeftEigenvectorSolvesTheAdjoint) {
  whirl::Model model = brake();
  whirl::BandOptions band;
  band.max_hz = 2000.0;
  const whirl::StabilityResult at = whirl::analyse_stability_sparse(model, band);
  const whirl::Mode& start = at.modes[at.least_stable];
  model.set("mu", 0.451);
  const whirl::SparseSystem s = model.assemble_sparse();
  const Eigen::VectorXd q = whirl::solve_equilibrium(s).q;
  const whirl::QuadraticEigenpair pair = whirl::refine_quadratic_eigenpair(
      s, s.tangent_stiffness(q), start.eigenvalue, start.state_vector.head(s.size()), true);
  ASSERT_TRUE(pair.converged);
  const std::complex<double> l = pair.value;
  ASSERT_EQ(pair.left.size(), s.size());
  const Eigen::MatrixXcd M = Eigen::MatrixXd(s.mass).cast<std::complex<double>>(),
                         C = Eigen::MatrixXd(s.damping).cast<std::complex<double>>(),
                         K = Eigen::MatrixXd(s.tangent_stiffness(q)).cast<std::complex<double>>();
  const Eigen::MatrixXcd Q = (l * l) * M + l * C + K;
  EXPECT_LE((Q.adjoint() * pair.left).norm(), 1e-12 * Q.norm() * pair.left.norm());
  EXPECT_LE(std::abs(pair.left.dot((2.0 * l * M + C) * pair.u) - 1.0), 1e-12);
  EXPECT_EQ(whirl::refine_quadratic_eigenpair(s, s.tangent_stiffness(q), l, pair.u).left.size(), 0);  // not asked
}

/// The least stable band eigenpair at mu = 0.3 refined at `mu` (with its left vector), on
/// the LU `kept` holds when it holds one; with `Q`, also Q(lambda) there (dense).
whirl::QuadraticEigenpair refine_at(double mu, const std::shared_ptr<whirl::PencilLU>& kept, Eigen::MatrixXcd* Q = nullptr) {
  whirl::Model model = brake();
  const whirl::Mode start = band_start(0.3);
  model.set("mu", mu);
  const whirl::SparseSystem s = model.assemble_sparse();
  const Eigen::VectorXd q = whirl::solve_equilibrium(s).q;
  const whirl::QuadraticEigenpair pair = whirl::refine_quadratic_eigenpair(
      s, s.tangent_stiffness(q), start.eigenvalue, start.state_vector.head(s.size()), true, kept);
  if (Q) {
    const std::complex<double> l = pair.value;
    *Q = (l * l) * Eigen::MatrixXd(s.mass).cast<std::complex<double>>() +
         l * Eigen::MatrixXd(s.damping).cast<std::complex<double>>() +
         Eigen::MatrixXd(s.tangent_stiffness(q)).cast<std::complex<double>>();
  }
  return pair;
}

// The Hopf search's last Newton values refine their pair on the LU of the value before
// (sparse_hopf.cpp): on an LU from a nearby parameter the pair takes no factorisation and is
// the one a new LU gives, its left vector too, to round-off; on one from far away the
// iteration stalls and a new LU is made, to the same pair. (The left vector's iteration
// once stopped at a residual of 1e-15 in entry-wise norms: its vector then depended on the
// LU, and the 9449-DOF brake's first Lyapunov coefficient moved in its sixth digit.)
TEST(SparsePath, APairOnAnEarlierPencilsLuIsTheSamePair) {
  const auto kept = whirl::make_pencil_lu();
  (void)refine_at(0.451, kept);
  Eigen::MatrixXcd Q;
  const whirl::QuadraticEigenpair on_kept = refine_at(0.4511, kept, &Q);
  const whirl::QuadraticEigenpair fresh = refine_at(0.4511, nullptr);
  ASSERT_TRUE(on_kept.converged && fresh.converged);
  EXPECT_EQ(on_kept.factorisations, 0);
  EXPECT_EQ(fresh.factorisations, 1);
  EXPECT_LE(std::abs(on_kept.value - fresh.value), 1e-13 * std::abs(fresh.value));
  ASSERT_EQ(on_kept.left.size(), fresh.left.size());
  for (const auto* pair : {&on_kept, &fresh})
    EXPECT_LE((Q.adjoint() * pair->left).norm(), 1e-15 * Q.norm() * pair->left.norm());
  // The same scale (w^H Q' u = 1 with c^H u = 1 for the same c): the same vectors.
  EXPECT_LE((on_kept.left - fresh.left).norm(), 1e-10 * fresh.left.norm());
  EXPECT_LE((on_kept.u - fresh.u).norm(), 1e-10 * fresh.u.norm());
  const auto far = whirl::make_pencil_lu();
  (void)refine_at(0.7, far);
  const whirl::QuadraticEigenpair stalled = refine_at(0.4511, far);
  ASSERT_TRUE(stalled.converged);
  EXPECT_EQ(stalled.factorisations, fresh.factorisations);  // one new LU, as without the kept one
  EXPECT_LE(std::abs(stalled.value - fresh.value), 1e-12 * std::abs(fresh.value));
}

// sparse_times (the reduction's products with its basis, 32 columns at a time) is A X.
TEST(SparsePath, SparseTimesIsTheProduct) {
  const whirl::SparseSystem s = brake().assemble_sparse();
  const Eigen::MatrixXd X = Eigen::MatrixXd::Random(s.size(), 70);  // two full blocks and a part
  const whirl::SparseMatrix A = s.stiffness + s.mass;
  const Eigen::MatrixXd product = whirl::sparse_times(whirl::RowMajorSparse(A), X);
  EXPECT_LE((product - Eigen::MatrixXd(A) * X).norm(), 1e-14 * (Eigen::MatrixXd(A).norm() * X.norm()));
  EXPECT_THROW((void)whirl::sparse_times(whirl::RowMajorSparse(A), X.topRows(3)), std::invalid_argument);
}

TEST(SparsePath, HopfPointEqualsDense) {
  const whirl::Model model = brake();
  const whirl::HopfResult dense = whirl::find_hopf(model);
  whirl::BandOptions band;
  band.max_hz = 2000.0;
  const whirl::HopfResult sparse = whirl::find_hopf(model, whirl::HopfOptions{}, band);
  ASSERT_TRUE(dense.ok() && sparse.ok()) << sparse.message;
  EXPECT_NEAR(sparse.critical_value, dense.critical_value, 1e-10);
  // Their difference is within the error that the critical eigenvalue's condition allows.
  EXPECT_LE(std::abs(sparse.critical_value - dense.critical_value), dense.critical_value_error);
  EXPECT_NEAR(sparse.eigenvalue_condition, dense.eigenvalue_condition, 1e-6 * dense.eigenvalue_condition);
  EXPECT_NEAR(sparse.frequency_hz, dense.frequency_hz, 1e-8 * dense.frequency_hz);
  EXPECT_NEAR(sparse.transversality, dense.transversality, 1e-4 * std::abs(dense.transversality));
  EXPECT_EQ(sparse.direction, dense.direction);
  EXPECT_LE((sparse.equilibrium - dense.equilibrium).norm(), 1e-10 * dense.equilibrium.norm());
  // The first-order form's left eigenvector, from the quadratic's (psi^H phi = 1 on both).
  ASSERT_EQ(sparse.left_eigenvector.size(), dense.left_eigenvector.size());
  EXPECT_LE((sparse.right_eigenvector - dense.right_eigenvector).norm(), 1e-7);
  EXPECT_LE((sparse.left_eigenvector - dense.left_eigenvector).norm(), 1e-7 * dense.left_eigenvector.norm());
  // The sparse normal form of the full system (Kuznetsov's formula, sparse solves) against the
  // dense centre manifold's reduced series at p0: the same complex c1. 1e-5: the two p0
  // differ by 1e-10 and the manifold's eigenvectors come from the QR of A.
  ASSERT_TRUE(sparse.lyapunov.has_value()) << sparse.message;
  whirl::LimitCycleOptions reduced;
  reduced.method = whirl::LimitCycleMethod::Reduced;
  reduced.hopf = dense;
  const whirl::LimitCycleResult chain = whirl::compute_limit_cycle(model, reduced);
  ASSERT_TRUE(chain.lyapunov.has_value()) << chain.message;
  EXPECT_LE(std::abs(sparse.lyapunov->c1 - chain.lyapunov->c1), 1e-5 * std::abs(chain.lyapunov->c1));
  EXPECT_EQ(sparse.lyapunov->supercritical, chain.lyapunov->supercritical);
  EXPECT_FALSE(dense.lyapunov.has_value());  // the dense search has no normal form
}

// The Hopf point's critical eigenvector, which the normal form takes, is converged to
// round-off, not only its eigenvalue. The followed pair's residual inverse iteration once
// formed Q(sigma)^-1 Q(lambda) u from the solves of M u, C u and K_t u, which cancel: the
// eigenvalue converged, u stopped at a residual of 5e-10 here (3e-9 on the 1077-DOF brake,
// where l1 then changed in its fourth digit with the search's path).
TEST(SparsePath, HopfEigenvectorIsConvergedToRoundOff) {
  whirl::Model model = brake();
  whirl::BandOptions band;
  band.max_hz = 2000.0;
  const whirl::HopfResult h = whirl::find_hopf(model, whirl::HopfOptions{}, band);
  ASSERT_TRUE(h.ok()) << h.message;
  model.set("mu", h.critical_value);
  const whirl::SparseSystem s = model.assemble_sparse();
  const Eigen::Index n = s.size();
  const Eigen::VectorXcd u = h.right_eigenvector.head(n), v = h.right_eigenvector.tail(n);  // v = lambda u
  const std::complex<double> lambda = u.dot(v) / u.squaredNorm();
  const Eigen::MatrixXd M(s.mass), C(s.damping), K(s.tangent_stiffness(h.equilibrium));
  const Eigen::VectorXcd r = (lambda * lambda) * (M * u) + lambda * (C * u) + K * u;
  const double scale = (K.cwiseAbs().sum() + std::abs(lambda) * C.cwiseAbs().sum() +
                        std::norm(lambda) * M.cwiseAbs().sum()) * u.cwiseAbs().sum();
  EXPECT_LE(r.cwiseAbs().sum() / scale, 1e-14);
  EXPECT_LE((v - lambda * u).norm(), 1e-14 * v.norm());
}

}  // namespace
