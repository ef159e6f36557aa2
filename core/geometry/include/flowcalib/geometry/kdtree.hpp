#pragma once
// A 3-D KD-tree over the columns of a point matrix (nanoflann underneath, kept out of this
// header). Built once; queries are const and thread-safe.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

class KdTree {
 public:
  explicit KdTree(const Matrix3X& points);  // keeps a reference: `points` must outlive the tree
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Index of the nearest point closer than sqrt(max_squared_distance) and its squared
  // distance, or index -1: a bound makes queries with no neighbour that near much faster.
  [[nodiscard]] std::pair<Eigen::Index, double> nearest(const Eigen::Vector3d& q,
                                                        double max_squared_distance = INFINITY) const;
  // The k nearest (fewer if the tree is smaller), nearest first.
  void knn(const Eigen::Vector3d& q, std::size_t k, std::vector<Eigen::Index>& indices,
           std::vector<double>& squared_distances) const;
  [[nodiscard]] const Matrix3X& points() const { return points_; }

 private:
  struct Index;
  const Matrix3X& points_;
  std::unique_ptr<Index> index_;
};

// Unit normals of the tree's points by PCA of each point's k nearest neighbours; zero where
// fewer than 3 or where they lie along a line (middle eigenvalue under 1 % of the largest).
// Each is computed the first time it is asked for: a registration needs those of the
// matched points only. Safe to ask from several threads; no answer depends on the order.
class LazyNormals {
 public:
  LazyNormals(const KdTree& tree, std::size_t k);
  ~LazyNormals();
  [[nodiscard]] Eigen::Vector3d operator()(Eigen::Index i) const;

 private:
  const KdTree& tree_;
  std::size_t k_;
  mutable Matrix3X normals_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> state_;  // 0 not computed, 1 being stored, 2 stored
};

}  // namespace flowcalib
