// Strict readers of matrix, DOF-label and contact-pair files (docs/fe-models.md "Files").

#include "matrix_files.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "whirl/model.hpp"

namespace whirl::detail {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, int line, const std::string& what) {
  std::ostringstream os;
  os << file.string();
  if (line > 0) os << ':' << line;
  os << ": " << what;
  throw ModelError(os.str());
}

std::ifstream open(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))  // a device or a pipe (/dev/zero) could be read for ever
    fail(file, 0, std::filesystem::exists(file, ec) ? "not a regular file" : "no such file");
  std::ifstream in(file);
  if (!in) fail(file, 0, "cannot open the file");
  return in;
}

/// True for a line with nothing to read (blank, or a comment starting with `comment`).
bool skip(const std::string& line, char comment) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string::npos || line[first] == comment;
}

/// Reads `row col value` lines into triplets (0-based), checking each against `rows`.
std::vector<Eigen::Triplet<double>> read_triplets(std::ifstream& in, const std::filesystem::path& file, int& line_no,
                                                  Eigen::Index rows, Eigen::Index cols, bool mirror, char comment,
                                                  long* lines_read = nullptr) {
  std::vector<Eigen::Triplet<double>> out;
  long count = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (skip(line, comment)) continue;
    std::istringstream is(line);
    long i = 0, j = 0;
    double v = 0.0;
    std::string rest;
    if (!(is >> i >> j >> v) || (is >> rest)) fail(file, line_no, "expected 'row column value', got '" + line + "'");
    if (i < 1 || j < 1 || (rows >= 0 && i > rows) || (cols >= 0 && j > cols))
      fail(file, line_no, "index (" + std::to_string(i) + ", " + std::to_string(j) + ") outside the matrix");
    if (!std::isfinite(v)) fail(file, line_no, "the value is not finite");
    out.emplace_back(i - 1, j - 1, v);
    if (mirror && i != j) out.emplace_back(j - 1, i - 1, v);
    ++count;
  }
  if (lines_read) *lines_read = count;
  return out;
}

Eigen::SparseMatrix<double> from_triplets(Eigen::Index rows, Eigen::Index cols, const std::vector<Eigen::Triplet<double>>& t) {
  Eigen::SparseMatrix<double> m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

/// The weighted slots `node_<side>1,<weight>1,...` of a contact-pair header, each column
/// after a comma.
std::string slot_columns(const std::string& side, const std::string& weight, std::size_t slots) {
  std::string s;
  for (std::size_t k = 1; k <= slots; ++k) s += ",node_" + side + std::to_string(k) + "," + weight + std::to_string(k);
  return s;
}

/// The slots of a contact-pair header's two sides: 0 for a single node (node_a or node_b).
struct PairHeader {
  std::size_t a = 0, b = 0;
};

/// The number of slots of `text` (",node_b1,w1,..." for side "b", weight "w"), or nullopt.
std::optional<std::size_t> count_slots(const std::string& text, const std::string& side, const std::string& weight) {
  const auto slots = static_cast<std::size_t>(std::count(text.begin(), text.end(), ',') / 2);
  if (slots == 0 || text != slot_columns(side, weight, slots)) return std::nullopt;
  return slots;
}

/// The header's slots: node to node `node_a,node_b,...`; node to surface
/// `node_a,node_b1,w1,...`; surface to surface `node_a1,wa1,...,node_b1,wb1,...`; nullopt
/// for any other line.
std::optional<PairHeader> header_slots(const std::string& line) {
  const std::string tail = ",area,nx,ny,nz,tx,ty,tz";
  if (line.size() <= tail.size() || line.compare(line.size() - tail.size(), tail.size(), tail) != 0) return std::nullopt;
  const std::string body = "," + line.substr(0, line.size() - tail.size());
  if (body == ",node_a,node_b") return PairHeader{};
  if (body.rfind(",node_a,", 0) == 0) {
    const auto b = count_slots(body.substr(7), "b", "w");
    return b ? std::optional<PairHeader>(PairHeader{0, *b}) : std::nullopt;
  }
  const std::size_t split = body.find(",node_b1,");
  if (split == std::string::npos) return std::nullopt;
  const auto a = count_slots(body.substr(0, split), "a", "wa"), b = count_slots(body.substr(split), "b", "wb");
  return a && b ? std::optional<PairHeader>(PairHeader{*a, *b}) : std::nullopt;
}

}  // namespace

Eigen::SparseMatrix<double> read_calculix_matrix(const std::filesystem::path& file, Eigen::Index rows) {
  std::ifstream in = open(file);
  int line_no = 0;
  const auto t = read_triplets(in, file, line_no, rows, rows, true, '#');
  Eigen::Index n = rows;
  if (n < 0)
    for (const auto& e : t) n = std::max<Eigen::Index>(n, e.row() + 1);
  if (t.empty()) fail(file, 0, "no matrix entries");
  return from_triplets(n, n, t);
}

Eigen::SparseMatrix<double> read_matrix_market(const std::filesystem::path& file) {
  std::ifstream in = open(file);
  std::string line;
  int line_no = 1;
  if (!std::getline(in, line) || line.rfind("%%MatrixMarket", 0) != 0)
    fail(file, 1, "not a Matrix Market file (the first line must start with %%MatrixMarket)");
  std::istringstream header(line.substr(14));
  std::string object, format, field, symmetry;
  header >> object >> format >> field >> symmetry;
  if (object != "matrix" || (format != "coordinate" && format != "array") || field != "real" ||
      (symmetry != "general" && symmetry != "symmetric"))
    fail(file, 1, "supported: 'matrix coordinate real general|symmetric' and 'matrix array real general', got '" +
                      line + "'");
  long rows = 0, cols = 0, entries = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (skip(line, '%')) continue;
    std::istringstream is(line);
    if (!(is >> rows >> cols) || rows < 1 || cols < 1) fail(file, line_no, "expected the sizes 'rows columns [entries]'");
    if (format == "coordinate" && !(is >> entries)) fail(file, line_no, "expected 'rows columns entries'");
    break;
  }
  if (rows < 1) fail(file, line_no, "no size line");
  if (format == "coordinate") {
    long stored = 0;
    const auto t = read_triplets(in, file, line_no, rows, cols, symmetry == "symmetric", '%', &stored);
    if (stored != entries)
      fail(file, line_no, std::to_string(stored) + " entries, the size line says " + std::to_string(entries));
    return from_triplets(rows, cols, t);
  }
  if (cols != 1 || symmetry != "general") fail(file, line_no, "an array must be one general column (a vector)");
  std::vector<Eigen::Triplet<double>> t;
  long i = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (skip(line, '%')) continue;
    std::istringstream is(line);
    double v = 0.0;
    std::string rest;
    if (!(is >> v) || (is >> rest) || !std::isfinite(v)) fail(file, line_no, "expected one finite value, got '" + line + "'");
    if (i >= rows) fail(file, line_no, "more values than the " + std::to_string(rows) + " rows");
    if (v != 0.0) t.emplace_back(i, 0, v);
    ++i;
  }
  if (i != rows) fail(file, line_no, std::to_string(i) + " values, the size line says " + std::to_string(rows));
  return from_triplets(rows, 1, t);
}

std::vector<DofLabel> read_calculix_dofs(const std::filesystem::path& file) {
  std::ifstream in = open(file);
  std::vector<DofLabel> out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (skip(line, '#')) continue;
    std::istringstream is(line);
    std::string label, rest;
    is >> label;
    const auto dot = label.find('.');
    DofLabel d;
    try {
      std::size_t used = 0;
      if (dot == std::string::npos) throw std::invalid_argument("no dot");
      d.node = std::stol(label.substr(0, dot), &used);
      if (used != dot) throw std::invalid_argument("node");
      d.direction = std::stoi(label.substr(dot + 1), &used);
      if (used != label.size() - dot - 1) throw std::invalid_argument("direction");
    } catch (const std::exception&) {
      fail(file, line_no, "expected 'node.direction', got '" + line + "'");
    }
    if ((is >> rest) || d.node < 1 || d.direction < 1 || d.direction > 6)
      fail(file, line_no, "expected 'node.direction' (direction 1 to 6), got '" + line + "'");
    out.push_back(d);
  }
  if (out.empty()) fail(file, 0, "no DOF labels");
  return out;
}

std::vector<ContactPairRow> read_contact_pairs(const std::filesystem::path& file) {
  std::ifstream in = open(file);
  std::string line;
  int line_no = 1;
  if (!std::getline(in, line)) line.clear();
  line = line.substr(0, line.find_last_not_of(" \r") + 1);
  const std::optional<PairHeader> header = header_slots(line);
  if (!header)
    fail(file, 1, "the first line must be the header 'node_a,node_b,area,nx,ny,nz,tx,ty,tz' (node to node), "
                  "'node_a,node_b1,w1,...,node_bK,wK,area,nx,ny,nz,tx,ty,tz' (node to surface, K face nodes; K = 4: "
                  "'node_a" + slot_columns("b", "w", 4) + ",area,nx,ny,nz,tx,ty,tz') or "
                  "'node_a1,wa1,...,node_aJ,waJ,node_b1,wb1,...,node_bK,wbK,area,nx,ny,nz,tx,ty,tz' (a point of "
                  "a face of each body)");
  const std::size_t slots_a = std::max<std::size_t>(header->a, 1), slots_b = std::max<std::size_t>(header->b, 1);
  const std::size_t geometry = (header->a ? 2 * slots_a : 1) + (header->b ? 2 * slots_b : 1);  // area's column
  const std::size_t columns = geometry + 7;
  std::vector<ContactPairRow> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (skip(line, '#')) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() != columns)
      fail(file, line_no, "expected " + std::to_string(columns) + " comma-separated values, got " +
                              std::to_string(cells.size()));
    std::vector<double> v(columns);
    for (std::size_t k = 0; k < columns; ++k) {
      std::size_t used = 0;
      try {
        v[k] = std::stod(cells[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || cells[k].find_first_not_of(" \r", used) != std::string::npos || !std::isfinite(v[k]))
        fail(file, line_no, "value " + std::to_string(k + 1) + " ('" + cells[k] + "') is not a finite number");
    }
    ContactPairRow r;
    // One side's used slots from column `first`: (node, weight), the weights summing to 1.
    const auto side = [&](std::size_t first, std::size_t slots, bool weighted, const char* body, const char* weight) {
      std::vector<std::pair<long, double>> nodes;
      double sum = 0.0;
      for (std::size_t s = 0; s < slots; ++s) {
        const std::size_t at = first + (weighted ? 2 * s : s);
        const double x = v[at], w = weighted ? v[at + 1] : 1.0;
        // A node id: a whole number, positive (0 only in an unused slot of a face).
        if (!(x >= 0.0 && x < 1e15 && std::floor(x) == x) || (x == 0.0 && !weighted))
          fail(file, line_no, "node ids must be positive integers (an unused slot of a face: node 0, weight 0)");
        const auto id = static_cast<long>(x);
        if (!(w >= -0.25 - 1e-9 && w <= 1.0 + 1e-9))
          fail(file, line_no, "weight " + std::string(weight) + std::to_string(s + 1) + " ('" + cells[at + 1] +
                                  "') is outside [-0.25, 1]");
        if (id == 0) {
          if (w != 0.0) fail(file, line_no, "an unused slot (node 0) must have weight 0");
          continue;
        }
        const auto same = [&](const auto& e) { return e.first == id; };
        if (std::any_of(r.a.begin(), r.a.end(), same) || std::any_of(nodes.begin(), nodes.end(), same))
          fail(file, line_no, "node " + std::to_string(id) + " appears twice in the pair");
        nodes.emplace_back(id, w);
        sum += w;
      }
      if (nodes.empty()) fail(file, line_no, std::string("the pair has no node on body ") + body);
      if (std::abs(sum - 1.0) > 1e-9) {
        std::ostringstream os;
        os.precision(17);
        os << "the weights of body " << body << " must sum to 1 (to 1e-9), they sum to " << sum;
        fail(file, line_no, os.str());
      }
      return nodes;
    };
    r.a = side(0, slots_a, header->a > 0, "a", "wa");
    r.b = side(header->a ? 2 * slots_a : 1, slots_b, header->b > 0, "b", header->a ? "wb" : "w");
    r.area = v[geometry];
    if (!(r.area > 0.0)) fail(file, line_no, "the area must be positive");
    r.normal = {v[geometry + 1], v[geometry + 2], v[geometry + 3]};
    r.sliding = {v[geometry + 4], v[geometry + 5], v[geometry + 6]};
    if (std::abs(r.normal.norm() - 1.0) > 1e-6) fail(file, line_no, "the normal must be a unit vector");
    if (r.sliding.norm() > 1e-12 && std::abs(r.sliding.norm() - 1.0) > 1e-6)
      fail(file, line_no, "the sliding direction must be a unit vector (or zero)");
    r.line = line_no;
    out.push_back(r);
  }
  if (out.empty()) fail(file, line_no, "no contact pairs");
  return out;
}

}  // namespace whirl::detail
