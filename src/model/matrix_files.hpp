#pragma once
// Readers of the matrix files a model's [matrices] and [[contact_pairs]] name
// (docs/fe-models.md): CalculiX's .sti/.mas/.dof, Matrix Market, contact-pair CSV.
// Every reader throws ModelError naming the file and line of the first bad entry.

#include <Eigen/SparseCore>
#include <filesystem>
#include <string>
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

/// One row of a contact-pair CSV (header `node_a,node_b,area,nx,ny,nz,tx,ty,tz`).
struct ContactPairRow {
  long node_a = 0, node_b = 0;
  double area = 0.0;
  Eigen::Vector3d normal, sliding;
  int line = 0;
};
[[nodiscard]] std::vector<ContactPairRow> read_contact_pairs(const std::filesystem::path& file);

}  // namespace whirl::detail
