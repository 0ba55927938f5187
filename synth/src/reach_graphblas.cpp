// Reach sets with SuiteSparse:GraphBLAS: with B = I + A over the free cells
// (A the one-step move relation), R_k = R_{k-1} (LOR.LAND) B, and the cells
// first reached at depth k are that product masked by the complement of the
// structure of R_{k-1}. Only the balls are ever stored: nnz(R_K) = cells x
// ball size.

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "reach_engines.hpp"

extern "C" {
#include <GraphBLAS.h>
}

namespace pshield::detail {

namespace {

void ok(GrB_Info info, const char* what) {
  if (info != GrB_SUCCESS)
    throw std::runtime_error(std::string("GraphBLAS: ") + what + " failed (" + std::to_string(info) + ")");
}

class Matrix {
 public:
  Matrix(GrB_Index n) { ok(GrB_Matrix_new(&m_, GrB_BOOL, n, n), "GrB_Matrix_new"); }
  Matrix(const Matrix&) = delete;
  Matrix& operator=(const Matrix&) = delete;
  ~Matrix() { GrB_Matrix_free(&m_); }
  GrB_Matrix get() const { return m_; }

 private:
  GrB_Matrix m_ = nullptr;
};

void init_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { ok(GrB_init(GrB_NONBLOCKING), "GrB_init"); });
}

}  // namespace

std::vector<Ball> graphblas_balls(const Grid& grid, MotionModel motion, int horizon) {
  init_once();
  std::vector<GrB_Index> rank(grid.cell_count(), 0);
  std::vector<Cell> cell;
  for (Cell c = 0; c < grid.cell_count(); ++c) {
    if (grid.is_free(c)) {
      rank[c] = cell.size();
      cell.push_back(c);
    }
  }
  const GrB_Index n = cell.size();
  std::vector<GrB_Index> I;
  std::vector<GrB_Index> J;
  for (GrB_Index r = 0; r < n; ++r) {
    I.push_back(r);
    J.push_back(r);
    for (Action a : motion.moves()) {
      if (auto t = motion.step(grid, cell[r], a)) {
        I.push_back(r);
        J.push_back(rank[*t]);
      }
    }
  }
  std::unique_ptr<bool[]> X(new bool[I.size()]);
  for (std::size_t k = 0; k < I.size(); ++k) X[k] = true;

  Matrix B(n);
  ok(GrB_Matrix_build_BOOL(B.get(), I.data(), J.data(), X.get(), I.size(), GrB_LOR), "build B");
  Matrix R(n);  // R_0 = I
  {
    std::vector<GrB_Index> d(n);
    for (GrB_Index r = 0; r < n; ++r) d[r] = r;
    std::unique_ptr<bool[]> t(new bool[n]);
    for (GrB_Index r = 0; r < n; ++r) t[r] = true;
    ok(GrB_Matrix_build_BOOL(R.get(), d.data(), d.data(), t.get(), n, GrB_LOR), "build I");
  }
  std::vector<Ball> balls(grid.cell_count());
  for (GrB_Index r = 0; r < n; ++r) balls[cell[r]].emplace_back(0, cell[r]);
  for (int k = 1; k <= horizon; ++k) {
    Matrix fresh(n);
    // fresh<!struct(R), replace> = R lor.land B
    ok(GrB_mxm(fresh.get(), R.get(), nullptr, GrB_LOR_LAND_SEMIRING_BOOL, R.get(), B.get(), GrB_DESC_RSC), "mxm");
    GrB_Index nv = 0;
    ok(GrB_Matrix_nvals(&nv, fresh.get()), "nvals");
    if (nv == 0) break;
    std::vector<GrB_Index> fi(nv);
    std::vector<GrB_Index> fj(nv);
    std::unique_ptr<bool[]> fx(new bool[nv]);
    ok(GrB_Matrix_extractTuples_BOOL(fi.data(), fj.data(), fx.get(), &nv, fresh.get()), "extractTuples");
    for (GrB_Index e = 0; e < nv; ++e) balls[cell[fi[e]]].emplace_back(static_cast<std::uint16_t>(k), cell[fj[e]]);
    ok(GrB_Matrix_eWiseAdd_BinaryOp(R.get(), nullptr, nullptr, GrB_LOR, R.get(), fresh.get(), nullptr), "eWiseAdd");
  }
  return balls;
}

}  // namespace pshield::detail
