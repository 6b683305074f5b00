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

/// One row of a contact-pair CSV. Two headers (docs/fe-models.md "Contact on a meshed interface"):
///   node-to-node     `node_a,node_b,area,nx,ny,nz,tx,ty,tz`: b = {(node_b, 1)};
///   node-to-surface  `node_a,node_b1,w1,...,node_bK,wK,area,nx,ny,nz,tx,ty,tz`, K >= 1 slots
///                    (3, 4, 6 or 8 for the faces of linear and quadratic solids): the point
///                    of a face of body b, sum_i w_i x_bi (an unused slot is node 0, weight 0),
///                    so that g = n . (u_a - sum_i w_i u_bi).
/// `b` holds the used slots (node, weight); the weights sum to 1, each in [-1/4, 1] (the range
/// of the quadratic faces' shape functions; a linear face's are in [0, 1]).
struct ContactPairRow {
  long node_a = 0;
  std::vector<std::pair<long, double>> b;
  double area = 0.0;
  Eigen::Vector3d normal, sliding;
  int line = 0;
};
[[nodiscard]] std::vector<ContactPairRow> read_contact_pairs(const std::filesystem::path& file);

}  // namespace whirl::detail
