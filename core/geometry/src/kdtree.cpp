#include "flowcalib/geometry/kdtree.hpp"

#include <nanoflann.hpp>

#include "flowcalib/geometry/geometry.hpp"

namespace flowcalib {
namespace {

struct Adaptor {
  const Matrix3X& m;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(m.cols()); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return m(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3, std::size_t>;

}  // namespace

struct KdTree::Index {
  Adaptor adaptor;
  Tree tree;
  explicit Index(const Matrix3X& m) : adaptor{m}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
};

KdTree::KdTree(const Matrix3X& points) : points_(points), index_(std::make_unique<Index>(points)) {}
KdTree::~KdTree() = default;

std::pair<Eigen::Index, double> KdTree::nearest(const Eigen::Vector3d& q, double max_squared_distance) const {
  std::size_t index = 0;
  double d2 = INFINITY;
  if (points_.cols() == 0) return {-1, INFINITY};
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&index, &d2);
  d2 = max_squared_distance;  // the search only enters cells closer than this
  index_->tree.findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (result.size() == 0) return {-1, INFINITY};
  return {static_cast<Eigen::Index>(index), d2};
}

void KdTree::knn(const Eigen::Vector3d& q, std::size_t k, std::vector<Eigen::Index>& indices,
                 std::vector<double>& squared_distances) const {
  std::vector<std::size_t> found(k);
  squared_distances.resize(k);
  const std::size_t n = points_.cols() > 0 ? index_->tree.knnSearch(q.data(), k, found.data(), squared_distances.data()) : 0;
  indices.assign(found.begin(), found.begin() + static_cast<long>(n));
  squared_distances.resize(n);
}

namespace {

Eigen::Vector3d pca_normal(const KdTree& tree, Eigen::Index i, std::size_t k) {
  thread_local std::vector<Eigen::Index> idx;
  thread_local std::vector<double> d2;
  const Matrix3X& p = tree.points();
  tree.knn(p.col(i), k, idx, d2);
  if (idx.size() < 3) return Eigen::Vector3d::Zero();
  const auto pca = principal_axes(p, idx);
  // Neighbours along a line (one LiDAR ring, a pole's edge) fix no plane: no normal.
  if (pca.eigenvalues(1) < 0.01 * pca.eigenvalues(2)) return Eigen::Vector3d::Zero();
  return pca.axes.col(0);  // smallest eigenvalue
}

}  // namespace

LazyNormals::LazyNormals(const KdTree& tree, std::size_t k)
    : tree_(tree),
      k_(k),
      normals_(3, tree.points().cols()),
      state_(new std::atomic<std::uint8_t>[static_cast<std::size_t>(tree.points().cols())]()) {}

LazyNormals::~LazyNormals() = default;

Eigen::Vector3d LazyNormals::operator()(Eigen::Index i) const {
  auto& state = state_[static_cast<std::size_t>(i)];
  if (state.load(std::memory_order_acquire) == 2) return normals_.col(i);
  const Eigen::Vector3d n = pca_normal(tree_, i, k_);
  std::uint8_t expected = 0;
  if (state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {  // one thread stores it
    normals_.col(i) = n;
    state.store(2, std::memory_order_release);
  }
  return n;
}

}  // namespace flowcalib
