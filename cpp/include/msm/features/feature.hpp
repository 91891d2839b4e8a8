#pragma once
/// @file A feature of the object's configuration: a value s, its dimension, and its
/// Jacobian ds/dx with respect to the twin's node positions (ViSP's vpBasicFeature: a value
/// and its interaction matrix). The controller's interaction matrix is then
///   A_s = (ds/dx) A,   b_s = (ds/dx) b                                     (5.9), (5.31)
/// with A and b of (3.69) computed for the feature's nodes().
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

#include "msm/perception/perception.hpp"

namespace msm {

/// ds/dx: dimension() rows, dim * nodes().size() columns (x, y[, z] per node).
using FeatureJacobian = Eigen::SparseMatrix<double, Eigen::RowMajor>;

class Feature {
 public:
  virtual ~Feature() = default;
  virtual std::string name() const = 0;
  /// Size of s.
  virtual int dimension() const = 0;
  /// Coordinates per node the feature reads (the model's dim: 2 for planar objects).
  virtual int coords() const = 0;
  /// The twin's nodes s depends on, in the order of x's columns below.
  virtual const std::vector<int>& nodes() const = 0;
  /// s at node positions x (3 x K, the positions of nodes(), m).
  virtual Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const = 0;
  /// ds/dx at x (3 x K): dimension() x (coords() K), sparse.
  virtual FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const = 0;
  /// s as measured: from the percept (the observed points, camera frame).
  virtual Eigen::VectorXd measure(const Percept& percept) const = 0;
  /// s* of the target points (3 x K, m). A feature with a reference taken from the target
  /// (the 3D moments' desired orientation R*) sets it here; then value(points) = s*.
  virtual Eigen::VectorXd target(const Eigen::Ref<const Eigen::Matrix3Xd>& points) { return value(points); }
  /// Called by the loop once per measured period with the measured points (3 x K), before
  /// measure(): a feature whose value rests on a choice that must stay consistent between
  /// periods (the order and signs of eigenvectors) makes it here, so that value() and
  /// jacobian() stay functions of x within the period (the finite-difference tests).
  virtual void track(const Eigen::Ref<const Eigen::Matrix3Xd>& /*points*/) {}
  /// How well s is determined at x, in [0, 1] (1: perfectly; near 0: its Jacobian blows up),
  /// logged every period: 1 for points, the inverse condition number of the least-squares
  /// fit for the Fourier descriptors, the smallest relative eigenvalue gap for the moments.
  virtual double condition(const Eigen::Ref<const Eigen::Matrix3Xd>& /*x*/) const { return 1.0; }
};

/// Symmetric Hausdorff distance between two point sets (3 x K and 3 x L, m): the largest
/// distance from a point of either set to the nearest point of the other [Taha & Hanbury
/// 2015]; NaN columns are skipped. O(K L): the contour and surface point sets of chapter 5.
double hausdorff_distance(const Eigen::Ref<const Eigen::Matrix3Xd>& a, const Eigen::Ref<const Eigen::Matrix3Xd>& b);

/// Feature points (3.2): s = (x_1, y_1[, z_1], ..., x_Q, ...), the stacked positions of Q
/// nodes; ds/dx = I. Point q of the percept is node q.
class PointFeature : public Feature {
 public:
  /// `dim`: 2 or 3; `nodes`: the twin's feature nodes.
  PointFeature(int dim, std::vector<int> nodes);
  std::string name() const override { return "points"; }
  int dimension() const override { return dim_ * static_cast<int>(nodes_.size()); }
  int coords() const override { return dim_; }
  const std::vector<int>& nodes() const override { return nodes_; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  Eigen::VectorXd measure(const Percept& percept) const override;

 private:
  int dim_;
  std::vector<int> nodes_;
};

/// A mixed vector (chapter 5): features stacked, s = (s_1, ..., s_n), each reading its own
/// nodes (feature points beside a shape descriptor of the contour or surface, say). nodes()
/// is the union of the parts' nodes in order of first appearance, so a node two parts read
/// is one column of x and one percept point; ds/dx stacks the parts' Jacobians with their
/// columns put at their nodes' places. target(), track() and measure() go to every part
/// with its own points; condition() is the worst part's.
class StackedFeature : public Feature {
 public:
  /// `parts`: at least two, all reading the same coords() (2 or 3).
  explicit StackedFeature(std::vector<std::shared_ptr<Feature>> parts);
  /// The parts' names joined by '+', e.g. "points+moments".
  std::string name() const override { return name_; }
  int dimension() const override { return dimension_; }
  int coords() const override { return parts_.front()->coords(); }
  const std::vector<int>& nodes() const override { return nodes_; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  Eigen::VectorXd measure(const Percept& percept) const override;
  Eigen::VectorXd target(const Eigen::Ref<const Eigen::Matrix3Xd>& points) override;
  void track(const Eigen::Ref<const Eigen::Matrix3Xd>& points) override;
  double condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  const std::vector<std::shared_ptr<Feature>>& parts() const { return parts_; }
  /// Where part i's values start in s.
  int offset(size_t i) const { return offsets_.at(i); }

 private:
  /// Part i's columns of x (3 x nodes().size()).
  Eigen::Matrix3Xd columns(size_t i, const Eigen::Ref<const Eigen::Matrix3Xd>& x) const;
  std::vector<std::shared_ptr<Feature>> parts_;
  std::vector<int> nodes_;
  std::vector<std::vector<int>> index_;  ///< part i's node j is nodes_[index_[i][j]]
  std::vector<int> offsets_;
  int dimension_ = 0;
  std::string name_;
};

/// Stacks the first `dim` coordinates of each column of `points` (3 x K) into a vector.
Eigen::VectorXd stack_points(const Eigen::Ref<const Eigen::Matrix3Xd>& points, int dim);
/// The inverse: a vector of dim per point into 3 x K (the rest zero).
Eigen::Matrix3Xd unstack_points(const Eigen::Ref<const Eigen::VectorXd>& v, int dim);

}  // namespace msm
