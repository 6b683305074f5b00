#pragma once
// Readers of the matrix files a model's [matrices] and [[contact_pairs]] name
// (docs/fe-models.md): CalculiX's .sti/.mas/.dof, Matrix Market, contact-pair CSV.
// Every reader throws ModelError naming the file and line of the first bad entry.

#include <Eigen/SparseCore>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace whirl::detail {

/// A square matrix stored as `row col value` lines, 1-based: CalculiX's JOB.sti / JOB.mas
/// (one triangle of a symmetric matrix; `symmetric` mirrors it) or the body of a Matrix
/// Market coordinate file. `rows` is the expected dimension (< 0: the largest index).
[[nodiscard]] Eigen::SparseMatrix<double> read_calculix_matrix(const std::filesystem::path& file, Eigen::Index rows);

/// A Matrix Market file: `coordinate real {general|symmetric}` (a sparse matrix) or
/// `array real general` with one column (a vector, returned as an n x 1 matrix).
/// Eigen's loadMarket is not used: it neither mirrors symmetric storage nor reports a
/// malformed or out-of-range line (it prints to stderr and goes on).
[[nodiscard]] Eigen::SparseMatrix<double> read_matrix_market(const std::filesystem::path& file);

/// CalculiX's JOB.dof: one `node.direction` per matrix row (direction 1, 2, 3 = x, y, z).
struct DofLabel {
  long node = 0;
  int direction = 0;
};
[[nodiscard]] std::vector<DofLabel> read_calculix_dofs(const std::filesystem::path& file);

/// One row of a contact-pair CSV. Three headers (docs/fe-models.md "Contact on a meshed interface"):
///   node to node        `node_a,node_b,area,nx,ny,nz,tx,ty,tz`: a = {(node_a, 1)}, b = {(node_b, 1)};
///   node to surface     `node_a,node_b1,w1,...,node_bK,wK,area,nx,ny,nz,tx,ty,tz`, K >= 1 slots
///                       (3, 4, 6 or 8 for the faces of linear and quadratic solids): the point
///                       of a face of body b, sum_i w_i x_bi (an unused slot is node 0, weight 0);
///   surface to surface  `node_a1,wa1,...,node_aJ,waJ,node_b1,wb1,...,node_bK,wbK,area,...`:
///                       a point of a face of each body (the quadrature points of a's faces).
/// So g = n . (sum_j wa_j u_aj - sum_i w_i u_bi). `a` and `b` hold the used slots (node,
/// weight); each side's weights sum to 1, each in [-1/4, 1] (the range of the quadratic faces'
/// shape functions; a linear face's are in [0, 1]).
struct ContactPairRow {
  std::vector<std::pair<long, double>> a, b;
  double area = 0.0;
  Eigen::Vector3d normal, sliding;
  int line = 0;
};
[[nodiscard]] std::vector<ContactPairRow> read_contact_pairs(const std::filesystem::path& file);

}  // namespace whirl::detail
