#define EIGEN_DONT_PARALLELIZE  // determinism: parallelism is ours, over samples and restarts
#include "hvt/identification/wkm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "hvt/identification/analysis.hpp"
#include "hvt/identification/internal/random.hpp"

namespace hvt::identification {
namespace {

using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr int kDims = 4;  // neighbour-space points are padded to 4 dimensions

// ---------------------------------------------------------------------------------------------
// kd-tree over ≤ 4-dimensional points, for k nearest neighbours with large k.
class KdTree {
 public:
  explicit KdTree(const std::vector<double>& pts) : n_(static_cast<int>(pts.size() / kDims)) {
    order_.resize(static_cast<std::size_t>(n_));
    for (int i = 0; i < n_; ++i) order_[static_cast<std::size_t>(i)] = i;
    src_ = &pts;
    nodes_.reserve(static_cast<std::size_t>(2 * n_ / kLeaf + 4));
    Build(0, n_);
    // Points in tree order for cache-friendly leaf scans.
    pts_.resize(pts.size());
    for (int i = 0; i < n_; ++i) {
      for (int d = 0; d < kDims; ++d) {
        pts_[static_cast<std::size_t>(i * kDims + d)] =
            pts[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)] * kDims + d)];
      }
    }
  }

  /// The k nearest points of q (including q itself if it is a point), as (dist², index) in a
  /// max-heap in `heap`.
  void Knn(const double* q, int k, std::vector<std::pair<double, int>>* heap) const {
    heap->clear();
    Visit(0, q, static_cast<std::size_t>(k), heap);
  }

  /// All points within squared distance r2 of q, appended to `out` as (dist², index).
  void Range(const double* q, double r2, std::vector<std::pair<double, int>>* out) const {
    out->clear();
    RangeVisit(0, q, r2, out);
  }

 private:
  static constexpr int kLeaf = 32;
  struct Node {
    double lo[kDims], hi[kDims];
    int begin, end, left, right;
  };

  int Build(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    Node node;
    node.begin = begin;
    node.end = end;
    node.left = node.right = -1;
    for (int d = 0; d < kDims; ++d) {
      node.lo[d] = std::numeric_limits<double>::infinity();
      node.hi[d] = -std::numeric_limits<double>::infinity();
    }
    for (int i = begin; i < end; ++i) {
      const double* p = Src(order_[static_cast<std::size_t>(i)]);
      for (int d = 0; d < kDims; ++d) {
        node.lo[d] = std::min(node.lo[d], p[d]);
        node.hi[d] = std::max(node.hi[d], p[d]);
      }
    }
    if (end - begin > kLeaf) {
      int dim = 0;
      for (int d = 1; d < kDims; ++d) {
        if (node.hi[d] - node.lo[d] > node.hi[dim] - node.lo[dim]) dim = d;
      }
      if (node.hi[dim] > node.lo[dim]) {
        const int mid = begin + (end - begin) / 2;
        std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                         [&](int a, int b) {
                           const double pa = Src(a)[dim], pb = Src(b)[dim];
                           return pa < pb || (pa == pb && a < b);
                         });
        node.left = Build(begin, mid);
        node.right = Build(mid, end);
      }
    }
    nodes_[static_cast<std::size_t>(id)] = node;
    return id;
  }

  const double* Src(int i) const { return src_->data() + static_cast<std::size_t>(i) * kDims; }

  static double BoxDist2(const Node& nd, const double* q) {
    double s = 0.0;
    for (int d = 0; d < kDims; ++d) {
      const double e =
          q[d] < nd.lo[d] ? nd.lo[d] - q[d] : (q[d] > nd.hi[d] ? q[d] - nd.hi[d] : 0.0);
      s += e * e;
    }
    return s;
  }

  void Visit(int id, const double* q, std::size_t k,
             std::vector<std::pair<double, int>>* heap) const {
    const Node& nd = nodes_[static_cast<std::size_t>(id)];
    if (nd.left < 0) {
      for (int i = nd.begin; i < nd.end; ++i) {
        const double* p = pts_.data() + static_cast<std::size_t>(i) * kDims;
        double s = 0.0;
        for (int d = 0; d < kDims; ++d) {
          const double e = p[d] - q[d];
          s += e * e;
        }
        const int orig = order_[static_cast<std::size_t>(i)];
        if (heap->size() < k) {
          heap->emplace_back(s, orig);
          std::push_heap(heap->begin(), heap->end());
        } else if (std::make_pair(s, orig) < heap->front()) {
          std::pop_heap(heap->begin(), heap->end());
          heap->back() = {s, orig};
          std::push_heap(heap->begin(), heap->end());
        }
      }
      return;
    }
    const Node& l = nodes_[static_cast<std::size_t>(nd.left)];
    const Node& r = nodes_[static_cast<std::size_t>(nd.right)];
    const double dl = BoxDist2(l, q), dr = BoxDist2(r, q);
    const int first = dl <= dr ? nd.left : nd.right;
    const int second = dl <= dr ? nd.right : nd.left;
    const double d2 = std::max(dl, dr);
    Visit(first, q, k, heap);
    if (heap->size() < k || d2 <= heap->front().first) Visit(second, q, k, heap);
  }

  void RangeVisit(int id, const double* q, double r2,
                  std::vector<std::pair<double, int>>* out) const {
    const Node& nd = nodes_[static_cast<std::size_t>(id)];
    if (BoxDist2(nd, q) > r2) return;
    if (nd.left < 0) {
      for (int i = nd.begin; i < nd.end; ++i) {
        const double* p = pts_.data() + static_cast<std::size_t>(i) * kDims;
        double s = 0.0;
        for (int d = 0; d < kDims; ++d) {
          const double e = p[d] - q[d];
          s += e * e;
        }
        if (s <= r2) out->emplace_back(s, order_[static_cast<std::size_t>(i)]);
      }
      return;
    }
    RangeVisit(nd.left, q, r2, out);
    RangeVisit(nd.right, q, r2, out);
  }

  int n_;
  const std::vector<double>* src_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
  std::vector<double> pts_;
};

// ---------------------------------------------------------------------------------------------
// Moment rows: per sample [packed upper x xᵀ, x y, x, y²] so that local sufficient statistics are
// plain sums of rows.
struct MomentLayout {
  int p = 0;
  int xx = 0, xy = 0, x = 0, yy = 0, width = 0;
  explicit MomentLayout(int p_) : p(p_) {
    xx = 0;
    xy = p * (p + 1) / 2;
    x = xy + p;
    yy = x + p;
    width = yy + 1;
  }
};

using Mat =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRegressors, kMaxRegressors>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRegressors, 1>;

struct LocalFailure {
  int row = -1;          // 0-based sample
  int column = -1;       // regressor index
  bool scatter = false;  // Q singular (regressor does not vary) rather than XᵀX
  bool ridged = false;   // fitted with the ridge term (row, column, scatter say why)
};

// log det and singularity test of a symmetric positive matrix by Jacobi-scaled LDLᵀ.
bool ScaledLdlt(const Mat& m, double rcond, Eigen::LDLT<Mat>* ldlt, Vec* dinv, double* logdet,
                int* weakest) {
  const auto k = m.rows();
  dinv->resize(k);
  double ld = 0.0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const double d = m(i, i);
    if (!(d > 0.0) || !std::isfinite(d)) {
      *weakest = static_cast<int>(i);
      return false;
    }
    (*dinv)[i] = 1.0 / std::sqrt(d);
    ld += std::log(d);
  }
  ldlt->compute(dinv->asDiagonal() * m * dinv->asDiagonal());
  const auto diag = ldlt->vectorD();
  Eigen::Index imin = 0;
  const double dmin = diag.minCoeff(&imin);
  if (!(dmin > rcond) || ldlt->info() != Eigen::Success) {
    int idx[kMaxRegressors] = {0, 1, 2, 3};
    const auto& tr = ldlt->transpositionsP();
    for (Eigen::Index i = 0; i < k; ++i) std::swap(idx[i], idx[tr.indices()[i]]);
    *weakest = idx[imin];
    return false;
  }
  for (Eigen::Index i = 0; i < k; ++i) ld += std::log(diag[i]);
  *logdet = ld;
  return true;
}

// ScaledLdlt of m; if m is near-singular but has a positive diagonal, of m + ridge·diag(m)
// instead (its scaled pivots are then ≥ ridge / (1 + ridge)), which replaces m. Returns false
// with *weakest set when even that fails; *ridged says whether the ridge was needed.
bool ScaledLdltOrRidge(Mat& m, double rcond, double ridge, Eigen::LDLT<Mat>* ldlt, Vec* dinv,
                       double* logdet, int* weakest, bool* ridged) {
  if (ScaledLdlt(m, rcond, ldlt, dinv, logdet, weakest)) return true;
  if (!(ridge > 0.0)) return false;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (!(m(i, i) > 0.0) || !std::isfinite(m(i, i))) return false;  // a zero column: no ridge
  }
  Mat r = m;
  r.diagonal() *= 1.0 + ridge;
  int unused = -1;
  if (!ScaledLdlt(r, rcond, ldlt, dinv, logdet, &unused)) return false;
  m = r;
  *ridged = true;
  return true;
}

using RowVec = Eigen::Matrix<double, 1, Eigen::Dynamic>;
using MapRowMat =
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
using ConstMapRowMat =
    Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// Chunks of kChunk consecutive samples share the incremental neighbour search (below).
constexpr int kChunk = 128;

// Moment rows of the samples with the columns and y scaled by col_scale and y_scale.
RowMat MomentRows(const Regression& reg, const MomentLayout& lay, const Eigen::VectorXd& col_scale,
                  double y_scale) {
  const int n = static_cast<int>(reg.rows());
  const int p = static_cast<int>(reg.cols());
  RowMat moments(n, lay.width);
  for (int k = 0; k < n; ++k) {
    double x[kMaxRegressors];
    for (int j = 0; j < p; ++j) x[j] = reg.X(k, j) * col_scale[j];
    const double y = reg.y[k] * y_scale;
    double* m = moments.row(k).data();
    int t = 0;
    for (int i = 0; i < p; ++i) {
      for (int j = i; j < p; ++j) m[t++] = x[i] * x[j];
    }
    for (int i = 0; i < p; ++i) m[lay.xy + i] = x[i] * y;
    for (int i = 0; i < p; ++i) m[lay.x + i] = x[i];
    m[lay.yy] = y * y;
  }
  return moments;
}

// Neighbour space: non-constant regressors standardised (mean 0, std 1), padded to 4 dims.
std::vector<double> NeighbourPoints(const Regression& reg, const std::vector<int>& nc) {
  const int n = static_cast<int>(reg.rows());
  std::vector<double> pts(static_cast<std::size_t>(n) * kDims, 0.0);
  for (std::size_t a = 0; a < nc.size(); ++a) {
    const auto col = reg.X.col(nc[a]);
    const double mean = col.mean();
    const double sd = std::sqrt((col.array() - mean).square().mean());
    const double inv = sd > 0.0 ? 1.0 / sd : 0.0;
    for (int k = 0; k < n; ++k)
      pts[static_cast<std::size_t>(k * kDims) + a] = (col[k] - mean) * inv;
  }
  return pts;
}

// One thread's sums of the moment rows over each sample's local dataset: its c nearest
// neighbours in regressor space (tree), or the time window of c samples (prefix sums).
// The first sample of a chunk runs a full k-NN search and sums its c moment rows; each next
// one runs a range search of radius r_prev + |q_j − q_{j−1}| (by the triangle inequality it
// holds the c nearest neighbours), selects the c nearest, and updates the sums by the rows
// that entered and left the set (consecutive samples share most neighbours). The chunking
// does not depend on the thread count, so the sums, and the results, are identical for any
// number of threads.
class NeighbourhoodSums {
 public:
  NeighbourhoodSums(const KdTree* tree, const std::vector<double>& pts, const RowMat& moments,
                    const RowMat& prefix, int c)
      : tree_(tree),
        pts_(pts),
        moments_(moments),
        prefix_(prefix),
        n_(static_cast<int>(moments.rows())),
        c_(c),
        sum_(moments.cols()),
        generation_(tree ? static_cast<std::size_t>(n_) : 0, -1) {
    heap_.reserve(static_cast<std::size_t>(c) + 1);
    previous_.reserve(static_cast<std::size_t>(c));
  }

  /// The sum of the moment rows of sample j's local dataset (samples in increasing order
  /// within a chunk).
  const RowVec& At(int j) {
    if (tree_) {
      TreeSum(j);
    } else {
      const int lo = std::clamp(j - (c_ - 1) / 2, 0, n_ - c_);
      sum_ = prefix_.row(lo + c_) - prefix_.row(lo);
    }
    return sum_;
  }

 private:
  // The range search from the previous sample's radius; false if it found fewer than c.
  bool RangeFromPrevious(int j, const double* qj) {
    if (j % kChunk == 0) return false;
    const double* qp = qj - kDims;
    double step = 0.0;
    for (int a = 0; a < kDims; ++a) step += (qj[a] - qp[a]) * (qj[a] - qp[a]);
    const double radius = (r_prev_ + std::sqrt(step)) * (1.0 + 1e-9) + 1e-300;
    tree_->Range(qj, radius * radius, &heap_);
    if (static_cast<int>(heap_.size()) < c_) return false;
    std::nth_element(heap_.begin(), heap_.begin() + (c_ - 1), heap_.end());
    heap_.resize(static_cast<std::size_t>(c_));
    r_prev_ = std::sqrt(heap_[static_cast<std::size_t>(c_ - 1)].first);
    return true;
  }

  void TreeSum(int j) {
    const double* qj = pts_.data() + static_cast<std::size_t>(j) * kDims;
    const bool incremental = RangeFromPrevious(j, qj);
    ++gen_;
    if (incremental) {
      for (const auto& h : heap_) {
        int& g = generation_[static_cast<std::size_t>(h.second)];
        if (g != gen_ - 1) sum_ += moments_.row(h.second);
        g = gen_;
      }
      for (int i : previous_) {
        if (generation_[static_cast<std::size_t>(i)] != gen_) sum_ -= moments_.row(i);
      }
    } else {
      tree_->Knn(qj, c_, &heap_);
      r_prev_ = std::sqrt(heap_.front().first);
      sum_.setZero();
      for (const auto& h : heap_) {
        sum_ += moments_.row(h.second);
        generation_[static_cast<std::size_t>(h.second)] = gen_;
      }
    }
    previous_.clear();
    for (const auto& h : heap_) previous_.push_back(h.second);
  }

  const KdTree* tree_;
  const std::vector<double>& pts_;
  const RowMat& moments_;
  const RowMat& prefix_;
  int n_, c_;
  RowVec sum_;
  std::vector<std::pair<double, int>> heap_;
  std::vector<int> generation_;
  std::vector<int> previous_;
  int gen_ = 0;
  double r_prev_ = 0.0;
};

// What BuildLocalModels fills per sample j (rows j of each; the local W = R⁻¹ blocks are kept
// until the features are centred).
struct LocalOutputs {
  LocalModels* lm;
  RowMat* wv;  // V⁻¹ blocks, p x p per row
  RowMat* wq;  // Q⁻¹ blocks, q x q per row
  Eigen::VectorXd* logdet;
  std::vector<LocalFailure>* fail;
};

// One thread's local fits (3.5–3.12) from a local dataset's moment sums.
class LocalFitter {
 public:
  LocalFitter(const WkmConfig& config, const MomentLayout& lay, const std::vector<int>& nc, int c,
              const Eigen::VectorXd& col_scale, double y_scale, LocalOutputs out)
      : config_(config),
        lay_(lay),
        nc_(nc),
        p_(lay.p),
        q_(static_cast<int>(nc.size())),
        c_(c),
        dof_(static_cast<double>(c - lay.p + 1)),  // (3.12)
        col_scale_(col_scale),
        y_scale_(y_scale),
        out_(out),
        ldlt_s_(lay.p),
        ldlt_q_(std::max(q_, 1)) {}

  /// Sample j's local model from its sums; a failure is left in out.fail[j].
  void Fit(int j, const RowVec& sum) {
    Mat s(p_, p_);
    Vec theta;
    double s2 = 0.0, ld_s = 0.0, ld_q = 0.0;
    bool s_ridged = false;
    LocalFailure& f = (*out_.fail)[static_cast<std::size_t>(j)];
    if (!SolveTheta(j, sum, &s, &theta, &s2, &ld_s, &s_ridged, &f)) return;
    Vec mean(q_);
    if (!FactorScatter(j, sum, s, s_ridged, &mean, &ld_q, &f)) return;
    Store(j, s, s2, theta, mean, ld_s, ld_q);
  }

 private:
  // θ_j and σ̂_j² of the local LS fit; *s = XᵀX (ridged if needed). False on a singular XᵀX.
  bool SolveTheta(int j, const RowVec& sum, Mat* s, Vec* theta, double* s2, double* ld_s,
                  bool* s_ridged, LocalFailure* f) {
    Vec b(p_);
    int t = 0;
    for (int i = 0; i < p_; ++i) {
      for (int k = i; k < p_; ++k) (*s)(i, k) = (*s)(k, i) = sum[t++];
      b[i] = sum[lay_.xy + i];
    }
    int weakest = -1;
    bool ridged = false;
    if (!ScaledLdltOrRidge(*s, config_.rcond, config_.ridge, &ldlt_s_, &dinv_s_, ld_s, &weakest,
                           &ridged)) {
      f->row = j;
      f->column = weakest;
      return false;
    }
    if (ridged) {
      f->column = weakest;
      f->ridged = true;
    }
    *s_ridged = ridged;
    *theta = dinv_s_.asDiagonal() * ldlt_s_.solve(dinv_s_.asDiagonal() * b);
    const double yy = sum[lay_.yy];
    double tb = 0.0;  // θᵀXᵀy (a plain loop: GCC 12 misreads Eigen's packet dot here)
    for (int i = 0; i < p_; ++i) tb += (*theta)[i] * b[i];
    const double sse = std::max(0.0, yy - tb);
    // A floor keeps V_j invertible for noise-free data (eᵀe = 0).
    *s2 = std::max(sse / dof_, 1e-14 * yy / c_ + 1e-300);
    return true;
  }

  // x̄_j and the factorised scatter Q_j (3.6, 3.10) of the non-constant regressors. False on a
  // singular Q_j.
  bool FactorScatter(int j, const RowVec& sum, const Mat& s, bool s_ridged, Vec* mean, double* ld_q,
                     LocalFailure* f) {
    Mat qm(q_, q_);
    for (int a = 0; a < q_; ++a) (*mean)[a] = sum[lay_.x + nc_[static_cast<std::size_t>(a)]] / c_;
    for (int a = 0; a < q_; ++a) {
      for (int b2 = 0; b2 < q_; ++b2) {
        qm(a, b2) = s(nc_[static_cast<std::size_t>(a)], nc_[static_cast<std::size_t>(b2)]) -
                    c_ * (*mean)[a] * (*mean)[b2];
      }
    }
    int weakest = -1;
    bool ridged = false;
    if (q_ > 0 && !ScaledLdltOrRidge(qm, config_.rcond, config_.ridge, &ldlt_q_, &dinv_q_, ld_q,
                                     &weakest, &ridged)) {
      f->row = j;
      f->column = nc_[static_cast<std::size_t>(weakest)];
      f->scatter = true;
      f->ridged = false;
      return false;
    }
    if (ridged && !s_ridged) {
      f->column = nc_[static_cast<std::size_t>(weakest)];
      f->scatter = true;
    }
    f->ridged = f->ridged || ridged;
    return true;
  }

  // W = R⁻¹: V⁻¹ = XᵀX / σ² needs no inverse; Q⁻¹ from its factorisation.
  void Store(int j, const Mat& s, double s2, const Vec& theta, const Vec& mean, double ld_s,
             double ld_q) {
    MapRowMat wvj(out_.wv->row(j).data(), p_, p_);
    wvj = s / s2;
    if (q_ > 0) {
      MapRowMat wqj(out_.wq->row(j).data(), q_, q_);
      const Mat ident = Mat::Identity(q_, q_);
      wqj = dinv_q_.asDiagonal() * ldlt_q_.solve(Mat(dinv_q_.asDiagonal() * ident));
    }
    (*out_.logdet)[j] = p_ * std::log(s2) - ld_s + ld_q;  // log det R_j
    LocalModels& lm = *out_.lm;
    lm.sigma2[j] = s2;
    for (int i = 0; i < p_; ++i) {
      lm.xi(j, i) = theta[i];
      lm.theta(j, i) = theta[i] * col_scale_[i] / y_scale_;
    }
    for (int a = 0; a < q_; ++a) lm.xi(j, p_ + a) = mean[a];
  }

  const WkmConfig& config_;
  const MomentLayout& lay_;
  const std::vector<int>& nc_;
  int p_, q_, c_;
  double dof_;
  const Eigen::VectorXd& col_scale_;
  double y_scale_;
  LocalOutputs out_;
  Eigen::LDLT<Mat> ldlt_s_, ldlt_q_;
  Vec dinv_s_, dinv_q_;
};

// A few near-singular neighbourhoods (a pause) are fitted with the ridge; many mean the data
// are singular, and the first of them is reported as if there were no ridge. Counts
// lm->ridged; throws SingularDataError for the first failed local dataset.
void ThrowIfSingular(const Regression& reg, const WkmConfig& config,
                     std::vector<LocalFailure>* fail, LocalModels* lm) {
  const int n = static_cast<int>(fail->size());
  const int c = config.neighbors;
  int first_ridged = -1;
  for (int j = 0; j < n; ++j) {
    if (!(*fail)[static_cast<std::size_t>(j)].ridged) continue;
    ++lm->ridged;
    if (first_ridged < 0) first_ridged = j;
  }
  if (first_ridged >= 0 && lm->ridged > config.max_ridged_fraction * n) {
    (*fail)[static_cast<std::size_t>(first_ridged)].row = first_ridged;
  }
  for (int j = 0; j < n; ++j) {
    const LocalFailure& f = (*fail)[static_cast<std::size_t>(j)];
    if (f.row < 0) continue;
    const std::string name = reg.names[static_cast<std::size_t>(f.column)];
    const std::string kind = config.neighborhood == Neighborhood::kRegressorSpace
                                 ? std::to_string(c) + " nearest neighbours"
                                 : "time window of " + std::to_string(c) + " samples";
    throw SingularDataError(
        reg.source + ": row " + std::to_string(f.row + 1) + ": the local dataset (" + kind +
        ") is singular: regressor '" + name + "' " +
        (f.scatter ? "does not vary within it"
                   : "is (nearly) constant or collinear with the other regressors in it") +
        "; use more --neighbors, another --neighborhood, or drop the regressor");
  }
}

// Centre the features globally (the cost is shift invariant; this limits cancellation in the
// expanded quadratic form), then precompute a_j, z_j and the weights w_j.
void CentreAndPrecompute(const RowMat& wv, const RowMat& wq, const Eigen::VectorXd& logdet,
                         LocalModels* lm) {
  const int n = lm->n, p = lm->p, q = lm->q, d = lm->d;
  const Eigen::RowVectorXd centre = lm->xi.colwise().mean();
  lm->xi.rowwise() -= centre;
  const double ld_min = logdet.minCoeff();
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd xi = lm->xi.row(j).transpose();
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(d, d);
    w.topLeftCorner(p, p) = ConstMapRowMat(wv.row(j).data(), p, p);
    if (q > 0) w.bottomRightCorner(q, q) = ConstMapRowMat(wq.row(j).data(), q, q);
    const Eigen::VectorXd wxi = w * xi;
    lm->a[j] = xi.dot(wxi);
    for (int i = 0; i < d; ++i) lm->z(j, i) = wxi[i];
    int t = d;
    for (int i = 0; i < p; ++i) {
      for (int k = i; k < p; ++k) lm->z(j, t++) = w(i, k);
    }
    for (int i = 0; i < q; ++i) {
      for (int k = i; k < q; ++k) lm->z(j, t++) = w(p + i, p + k);
    }
    lm->weight[j] = std::exp(-0.5 * (logdet[j] - ld_min));  // ∝ 1/√((2π)^d det R_j)
  }
}

LocalModels EmptyLocalModels(int n, int p, int q) {
  LocalModels lm;
  lm.n = n;
  lm.p = p;
  lm.q = q;
  lm.d = p + q;
  const int packed = p * (p + 1) / 2 + q * (q + 1) / 2;
  lm.xi.resize(n, lm.d);
  lm.z.resize(n, lm.d + packed);
  lm.a.resize(n);
  lm.weight.resize(n);
  lm.sigma2.resize(n);
  lm.theta.resize(n, p);
  return lm;
}

}  // namespace

LocalModels BuildLocalModels(const Regression& reg, const WkmConfig& config) {
  const int n = static_cast<int>(reg.rows());
  const int p = static_cast<int>(reg.cols());
  const int c = config.neighbors;
  if (c < p + 1 || c > n) {
    throw core::InputError(reg.source + ": --neighbors " + std::to_string(c) + " must be in " +
                           std::to_string(p + 1) + ".." + std::to_string(n) + " (more than the " +
                           std::to_string(p) + " regressors, at most the number of samples)");
  }
  const int c1 = reg.ConstantIndex();
  std::vector<int> nc;  // non-constant regressor columns
  for (int j = 0; j < p; ++j) {
    if (j != c1) nc.push_back(j);
  }
  const int q = static_cast<int>(nc.size());
  HVT_DEMAND(p <= kMaxRegressors, "too many regressors");

  // Internal scaling: columns and y to unit RMS (the clustering is invariant to it).
  Eigen::VectorXd col_scale(p);
  for (int j = 0; j < p; ++j) {
    const double rms = std::sqrt(reg.X.col(j).squaredNorm() / n);
    col_scale[j] = rms > 0.0 ? 1.0 / rms : 1.0;
  }
  const double y_rms = std::sqrt(reg.y.squaredNorm() / n);
  const double y_scale = y_rms > 0.0 ? 1.0 / y_rms : 1.0;
  const MomentLayout lay(p);
  const RowMat moments = MomentRows(reg, lay, col_scale, y_scale);

  std::vector<double> pts;
  std::unique_ptr<KdTree> tree;
  RowMat prefix;
  if (config.neighborhood == Neighborhood::kRegressorSpace) {
    pts = NeighbourPoints(reg, nc);
    tree = std::make_unique<KdTree>(pts);
  } else {
    prefix = RowMat::Zero(n + 1, lay.width);
    for (int k = 0; k < n; ++k) prefix.row(k + 1) = prefix.row(k) + moments.row(k);
  }

  LocalModels lm = EmptyLocalModels(n, p, q);
  Eigen::VectorXd logdet(n);
  RowMat wv(n, p * p), wq(n, std::max(1, q * q));
  std::vector<LocalFailure> fail(static_cast<std::size_t>(n));
  const LocalOutputs outputs{&lm, &wv, &wq, &logdet, &fail};
#pragma omp parallel
  {
    NeighbourhoodSums sums(tree.get(), pts, moments, prefix, c);
    LocalFitter fitter(config, lay, nc, c, col_scale, y_scale, outputs);
#pragma omp for schedule(dynamic, kChunk)
    for (int j = 0; j < n; ++j) fitter.Fit(j, sums.At(j));
  }
  ThrowIfSingular(reg, config, &fail, &lm);
  CentreAndPrecompute(wv, wq, logdet, &lm);
  return lm;
}

namespace {

// g(μ) such that ‖ξ − μ‖²_W = a + z·g: [−2μ ; packed μμᵀ with doubled off-diagonals].
void CentreTerms(const RowMat& mu, int p, int q, RowMat* g) {
  const int d = p + q;
  for (Eigen::Index i = 0; i < mu.rows(); ++i) {
    const double* m = mu.row(i).data();
    double* out = g->row(i).data();
    for (int k = 0; k < d; ++k) out[k] = -2.0 * m[k];
    int t = d;
    for (int a = 0; a < p; ++a) {
      for (int b = a; b < p; ++b) out[t++] = (a == b ? 1.0 : 2.0) * m[a] * m[b];
    }
    for (int a = 0; a < q; ++a) {
      for (int b = a; b < q; ++b) out[t++] = (a == b ? 1.0 : 2.0) * m[p + a] * m[p + b];
    }
  }
}

struct RestartResult {
  std::vector<int> labels;
  double cost = std::numeric_limits<double>::infinity();
  int iterations = 0;
};

// k-means++ seeding under the Mahalanobis cost: the s rows of mu; *best = each sample's cost
// to its nearest seed but the last.
void SeedCentres(const LocalModels& lm, int s, internal::Rng* rng, RowMat* mu,
                 Eigen::VectorXd* best) {
  const int n = lm.n;
  const Eigen::Index width = lm.z.cols();
  mu->row(0) = lm.xi.row(static_cast<Eigen::Index>(rng->Below(static_cast<uint64_t>(n))));
  best->setConstant(std::numeric_limits<double>::infinity());
  for (int c = 1; c < s; ++c) {
    RowMat g1(1, width);
    CentreTerms(mu->middleRows(c - 1, 1), lm.p, lm.q, &g1);
    double total = 0.0;
    for (int j = 0; j < n; ++j) {
      const double v = std::max(0.0, lm.a[j] + lm.z.row(j).dot(g1.row(0)));
      (*best)[j] = std::min((*best)[j], v);
      total += (*best)[j];
    }
    int pick = n - 1;
    if (total > 0.0 && std::isfinite(total)) {
      double u = rng->Uniform() * total;
      for (int j = 0; j < n; ++j) {
        u -= (*best)[j];
        if (u < 0.0) {
          pick = j;
          break;
        }
      }
    } else {
      pick = static_cast<int>(rng->Below(static_cast<uint64_t>(n)));
    }
    mu->row(c) = lm.xi.row(pick);
  }
}

// Each sample to its nearest centre under (3.8) (costs: n x s without a_j); *best its cost.
// Returns true if a label changed.
bool AssignToCentres(const LocalModels& lm, const RowMat& costs, Eigen::VectorXd* best,
                     std::vector<int>* labels) {
  bool changed = false;
  for (int j = 0; j < lm.n; ++j) {
    int arg = 0;
    double bc = costs(j, 0);
    for (int c = 1; c < costs.cols(); ++c) {
      if (costs(j, c) < bc) {
        bc = costs(j, c);
        arg = c;
      }
    }
    (*best)[j] = lm.a[j] + bc;
    if ((*labels)[static_cast<std::size_t>(j)] != arg) {
      (*labels)[static_cast<std::size_t>(j)] = arg;
      changed = true;
    }
  }
  return changed;
}

// (3.14): weighted centres; an empty cluster is re-seeded at the worst-fitted feature.
void UpdateCentres(const LocalModels& lm, const std::vector<int>& labels, RowMat* mu,
                   Eigen::VectorXd* wsum, Eigen::VectorXd* best) {
  const int n = lm.n;
  mu->setZero();
  wsum->setZero();
  for (int j = 0; j < n; ++j) {
    const int l = labels[static_cast<std::size_t>(j)];
    mu->row(l) += lm.weight[j] * lm.xi.row(j);
    (*wsum)[l] += lm.weight[j];
  }
  for (int c = 0; c < mu->rows(); ++c) {
    if ((*wsum)[c] > 0.0) {
      mu->row(c) /= (*wsum)[c];
      continue;
    }
    int members = 0;
    mu->row(c).setZero();
    for (int j = 0; j < n; ++j) {
      if (labels[static_cast<std::size_t>(j)] == c) {
        mu->row(c) += lm.xi.row(j);
        ++members;
      }
    }
    if (members > 0) {
      mu->row(c) /= members;  // all weights underflowed: plain mean
    } else {
      Eigen::Index far = 0;
      best->maxCoeff(&far);
      mu->row(c) = lm.xi.row(far);
      (*best)[far] = 0.0;
    }
  }
}

RestartResult OneRestart(const LocalModels& lm, int s, int max_iter, internal::Rng rng) {
  const int n = lm.n, d = lm.d;
  const Eigen::Index width = lm.z.cols();
  RowMat mu(s, d), g(s, width);
  RowMat costs(n, s);
  Eigen::VectorXd best(n);
  SeedCentres(lm, s, &rng, &mu, &best);
  RestartResult r;
  r.labels.assign(static_cast<std::size_t>(n), -1);
  Eigen::VectorXd wsum(s);
  for (int it = 0; it < max_iter; ++it) {
    CentreTerms(mu, lm.p, lm.q, &g);
    costs.noalias() = lm.z * g.transpose();  // (3.8) for all samples and centres at once
    const bool changed = AssignToCentres(lm, costs, &best, &r.labels);
    r.iterations = it + 1;
    if (!changed) break;
    UpdateCentres(lm, r.labels, &mu, &wsum, &best);
  }
  r.cost = best.sum();
  return r;
}

}  // namespace

WkmClustering ClusterLocalModels(const LocalModels& lm, int s, const WkmConfig& config,
                                 const ProgressFn& progress) {
  if (s < 1 || s > lm.n) {
    throw core::InputError("wkm: --states " + std::to_string(s) + " must be in 1.." +
                           std::to_string(lm.n));
  }
  if (config.restarts < 1) throw core::InputError("wkm: --restarts must be >= 1");
  const int restarts = config.restarts;
  std::vector<RestartResult> runs(static_cast<std::size_t>(restarts));
  int done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (int r = 0; r < restarts; ++r) {
    runs[static_cast<std::size_t>(r)] = OneRestart(lm, s, std::max(1, config.max_iterations),
                                                   internal::Rng::Stream(config.seed, r));
    if (progress) {
#pragma omp critical(wkm_progress)
      progress("wkm clustering", ++done, restarts);
    }
  }
  WkmClustering out;
  out.restart_costs.resize(static_cast<std::size_t>(restarts));
  for (int r = 0; r < restarts; ++r) {
    out.restart_costs[static_cast<std::size_t>(r)] = runs[static_cast<std::size_t>(r)].cost;
    if (runs[static_cast<std::size_t>(r)].cost <
        runs[static_cast<std::size_t>(out.best_restart)].cost) {
      out.best_restart = r;
    }
  }
  const double best = out.restart_costs[static_cast<std::size_t>(out.best_restart)];
  const double tol = config.cost_tolerance * std::max(std::abs(best), 1e-300);
  for (double c : out.restart_costs) out.restarts_at_minimum += std::abs(c - best) <= tol;
  out.cost = best;
  out.iterations = runs[static_cast<std::size_t>(out.best_restart)].iterations;
  out.labels = std::move(runs[static_cast<std::size_t>(out.best_restart)].labels);
  return out;
}

Model IdentifyWkm(const Regression& reg, const RegressionConfig& rc, int s, const WkmConfig& config,
                  const ProgressFn& progress) {
  if (progress) progress("wkm local models", 0, 1);
  const LocalModels lm = BuildLocalModels(reg, config);
  if (progress) progress("wkm local models", 1, 1);
  const WkmClustering cl = ClusterLocalModels(lm, s, config, progress);
  const int h = config.intensity_window == 0 ? AutoIntensityWindow(lm.n) : config.intensity_window;
  std::vector<int> seg = IntensityFilter(cl.labels, s, h);
  std::vector<StateModel> states;
  std::vector<int> fit = cl.labels;
  if (!EveryStateFittable(seg, s, static_cast<int>(reg.cols()))) {
    seg = cl.labels;  // a state won no intensity window: keep the unfiltered labels
  }
  if (config.refine_boundaries) {
    seg = RefineBoundaries(reg, seg, s, config.refine_rounds, &states,
                           MinSegment(config.min_segment, rc, reg));
    fit = seg;
  } else {
    states = FitStates(reg, cl.labels, s);
  }
  Model m = AssembleModel(reg, "wkm", std::move(states), fit, seg, rc);
  m.details = {
      {"cost", cl.cost},
      {"restarts", config.restarts},
      {"restarts_at_minimum", cl.restarts_at_minimum},
      {"best_restart", cl.best_restart},
      {"iterations", cl.iterations},
      {"neighbors", config.neighbors},
      {"neighborhood", config.neighborhood == Neighborhood::kRegressorSpace ? "knn" : "time"},
      {"intensity_window", h},
      {"ridged_local_datasets", lm.ridged},
      {"refine_boundaries", config.refine_boundaries},
      {"min_segment", MinSegment(config.min_segment, rc, reg)},
      {"seed", config.seed}};
  return m;
}

}  // namespace hvt::identification
