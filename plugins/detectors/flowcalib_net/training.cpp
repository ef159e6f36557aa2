#include "training.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "flowcalib/config/config.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/interrupt.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib::flowcalib_net {

using nn::Tensor;

void Standardizer::fit(const std::vector<const Tensor*>& columns) {
  const Eigen::Index rows = columns.front()->rows();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(rows), sq = Eigen::VectorXd::Zero(rows);
  double n = 0;
  for (const auto* c : columns) {
    const Eigen::MatrixXd d = c->cast<double>();
    sum += d.rowwise().sum();
    sq += d.array().square().matrix().rowwise().sum();
    n += static_cast<double>(d.cols());
  }
  const Eigen::VectorXd m = sum / n;
  const Eigen::ArrayXd var = (sq / n - m.cwiseProduct(m)).array().max(0.0);
  mean = m.cast<float>();
  inv_std = (var > 1e-12).select(var.sqrt().inverse(), 1.0).matrix().cast<float>();
}

Tensor Standardizer::apply(const Tensor& x) const {
  return inv_std.asDiagonal() * (x.colwise() - mean);
}

const Eigen::MatrixXf& feature_block(const DetectorSample& s, const std::string& name) {
  const auto it = s.features.find(name);
  if (it == s.features.end()) throw Error("flowcalib_net: sample " + s.id + " has no '" + name + "' features");
  return it->second;
}

namespace {

std::string shape_text(const Eigen::MatrixXf& m) { return std::to_string(m.rows()) + " x " + std::to_string(m.cols()); }

}  // namespace

Eigen::RowVectorXf geometric_row(const DetectorSample& s, const FeatureNames& names) {
  std::vector<const Eigen::MatrixXf*> blocks;
  Eigen::Index size = 0;
  for (const auto& name : names.geometric) {
    blocks.push_back(&feature_block(s, name));
    if (blocks.back()->rows() != 1)
      throw Error("flowcalib_net: sample " + s.id + ": '" + name + "' features are " + shape_text(*blocks.back()) +
                  ", the geometric branch takes one row");
    size += blocks.back()->cols();
  }
  Eigen::RowVectorXf row(size);
  Eigen::Index at = 0;
  for (const auto* b : blocks) row.segment(at, b->cols()) = *b, at += b->cols();
  return row;
}

Tensor geometric_input(const DetectorSample& s, const FeatureNames& names, const Shape& shape) {
  const Eigen::RowVectorXf g = geometric_row(s, names);
  if (g.cols() != shape.geometric_size)
    throw Error("flowcalib_net: sample " + s.id + ": '" + join(names.geometric) + "' features are " + std::to_string(g.cols()) +
                " values, the model takes " + std::to_string(shape.geometric_size));
  return g.transpose();
}

Tensor learned_input(const DetectorSample& s, const FeatureNames& names, const Shape& shape) {
  const auto& l = feature_block(s, names.learned);
  if (l.rows() != shape.points || l.cols() != shape.channels)
    throw Error("flowcalib_net: sample " + s.id + ": '" + names.learned + "' features are " + shape_text(l) + ", the model takes " +
                std::to_string(shape.points) + " x " + std::to_string(shape.channels));
  return l.transpose();
}

Inputs make_inputs(const LabelledSamples& set, const FeatureNames& names, const Shape& shape, const Scaling& scaling) {
  Inputs in;
  in.targets.resize(4, static_cast<Eigen::Index>(set.samples.size()));
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    const auto& s = *set.samples[i];
    if (shape.geometric) in.geometric.push_back(scaling.geometric.apply(geometric_input(s, names, shape)));
    if (shape.learned) in.learned.push_back(scaling.learned.apply(learned_input(s, names, shape)));
    const auto& t = set.truths[i];
    in.targets.col(static_cast<Eigen::Index>(i)) << float(t.misaligned()), float(t.perturbed[0]), float(t.perturbed[1]),
        float(t.perturbed[2]);
  }
  return in;
}

Batch make_batch(const Inputs& inputs, const std::vector<std::size_t>& rows, const Shape& shape) {
  Batch b;
  const auto n = static_cast<Eigen::Index>(rows.size());
  if (shape.geometric) {
    b.geometric.resize(shape.geometric_size, n);
    for (Eigen::Index j = 0; j < n; ++j) b.geometric.col(j) = inputs.geometric[rows[static_cast<std::size_t>(j)]];
  }
  if (shape.learned) {
    b.learned.resize(shape.channels, n * shape.points);
    for (Eigen::Index j = 0; j < n; ++j) b.learned.middleCols(j * shape.points, shape.points) = inputs.learned[rows[static_cast<std::size_t>(j)]];
  }
  return b;
}

double detection_loss(const Tensor& logits, const Tensor& targets, const Eigen::Vector4f& pos_weight, Tensor* grad) {
  Tensor g_global, g_axis;
  const Eigen::VectorXf w_global = pos_weight.head<1>(), w_axis = pos_weight.tail<3>();
  const double loss = nn::bce_with_logits(logits.topRows(1), targets.topRows(1), w_global, grad ? &g_global : nullptr) +
                      nn::bce_with_logits(logits.bottomRows(3), targets.bottomRows(3), w_axis, grad ? &g_axis : nullptr);
  if (grad) {
    grad->resize(4, logits.cols());
    grad->topRows(1) = g_global;
    grad->bottomRows(3) = g_axis;
  }
  return loss;
}

namespace {

Tensor targets_of(const Inputs& set, const std::vector<std::size_t>& rows) {
  Tensor t(4, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t j = 0; j < rows.size(); ++j) t.col(static_cast<Eigen::Index>(j)) = set.targets.col(static_cast<Eigen::Index>(rows[j]));
  return t;
}

Eigen::Vector4f positive_weights(const Inputs& train_set, bool balance) {
  Eigen::Vector4f w = Eigen::Vector4f::Ones();
  if (!balance) return w;
  for (int r = 0; r < 4; ++r) {
    const float pos = train_set.targets.row(r).sum(), neg = static_cast<float>(train_set.size()) - pos;
    if (pos > 0 && neg > 0) w[r] = neg / pos;
  }
  return w;
}

// Mean loss over a set, in evaluation mode, in batches.
double evaluate_loss(Network& net, const Inputs& set, int batch_size, const Eigen::Vector4f& w, ThreadPool& pool) {
  net.set_training(false);
  double sum = 0;
  for (std::size_t begin = 0; begin < set.size(); begin += static_cast<std::size_t>(batch_size)) {
    std::vector<std::size_t> rows;
    for (std::size_t i = begin; i < std::min(set.size(), begin + static_cast<std::size_t>(batch_size)); ++i) rows.push_back(i);
    const Batch batch = make_batch(set, rows, net.shape());
    sum += detection_loss(net.forward(batch, pool), targets_of(set, rows), w, nullptr) * static_cast<double>(rows.size());
  }
  return sum / static_cast<double>(set.size());
}

}  // namespace

TrainReport train(Network& net, const Inputs& train_set, const Inputs& validation, const TrainOptions& o, ThreadPool& pool,
                  const std::function<void(const std::string&)>& log) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Eigen::Vector4f w = positive_weights(train_set, o.balance_classes);
  nn::Adam adam(net.parameters(), {.lr = o.lr, .weight_decay = o.weight_decay, .decoupled = true});
  Rng rng(mix(static_cast<std::uint64_t>(o.seed), 1));
  std::vector<Tensor> best;
  TrainReport report;
  report.best_validation_loss = INFINITY;
  report.curve_csv = "epoch,train_loss,validation_loss,seconds\n";
  const auto batch = static_cast<std::size_t>(o.batch_size);
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    throw_if_interrupted();
    auto order = draw_indices(static_cast<std::ptrdiff_t>(train_set.size()), static_cast<std::ptrdiff_t>(train_set.size()), rng);
    for (std::size_t i = order.size(); i > 1; --i)  // a full shuffle: draw_indices keeps the order when taking all
      std::swap(order[i - 1], order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i))]);
    net.set_training(true);
    double train_loss = 0;
    for (std::size_t begin = 0; begin < order.size(); begin += batch) {
      // A last batch of one would give BatchNorm a single value: it joins the one before.
      const std::size_t end = order.size() - begin < batch + 2 ? order.size() : begin + batch;
      std::vector<std::size_t> rows(order.begin() + static_cast<std::ptrdiff_t>(begin), order.begin() + static_cast<std::ptrdiff_t>(end));
      const Batch b = make_batch(train_set, rows, net.shape());
      Tensor grad;
      for (auto* p : net.parameters()) p->grad.setZero();
      train_loss += detection_loss(net.forward(b, pool), targets_of(train_set, rows), w, &grad) * static_cast<double>(rows.size());
      net.backward(grad, pool);
      adam.step(&pool);
      if (end == order.size()) break;
    }
    train_loss /= static_cast<double>(train_set.size());
    const double val_loss = evaluate_loss(net, validation, o.batch_size, w, pool);
    if (!std::isfinite(val_loss) || !std::isfinite(train_loss))
      throw Error("flowcalib_net: the loss turned non-finite in epoch " + std::to_string(epoch));
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    char line[160];
    std::snprintf(line, sizeof line, "%d,%.6f,%.6f,%.2f\n", epoch, train_loss, val_loss, seconds);
    report.curve_csv += line;
    report.epochs = epoch;
    if (val_loss < report.best_validation_loss - o.min_delta) {
      report.best_validation_loss = val_loss;
      report.best_epoch = epoch;
      best = net.state_values();
    }
    if (epoch % 5 == 0 || epoch == 1)
      log("  flowcalib_net epoch " + std::to_string(epoch) + ": train loss " + std::to_string(train_loss) + ", validation loss " +
          std::to_string(val_loss) + " (" + std::to_string(static_cast<int>(seconds)) + " s)");
    if (epoch - report.best_epoch >= o.patience) break;
  }
  net.set_state(best);
  return report;
}

}  // namespace flowcalib::flowcalib_net
