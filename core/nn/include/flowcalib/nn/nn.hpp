#pragma once
// The project's small neural-network toolkit: float32, Eigen, forward and backward by hand.
// Tensors hold one column per point (or sample) and one row per feature, so a layer applied
// to every point is one matrix product: Linear over a (features x points) tensor is the
// shared per-point layer, PointNet's 1x1 convolution. Sequential cuts the columns into
// blocks small enough that a block's activations stay in the core's cache while it passes
// through the column-local layers, and shares the blocks among its pool's threads (block b
// on worker b % threads, in order). Layers that need every column at once (batch
// statistics, pooling over a sample's points) run between those stretches on the whole
// tensor. Gradients are summed per worker and then over workers in order, so the same seed
// and thread count give the same numbers.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace flowcalib::nn {

using Tensor = Eigen::MatrixXf;
using ConstView = Eigen::Map<const Tensor>;
using View = Eigen::Map<Tensor>;

// The gradient passed down through layers, in two buffers that keep their storage from
// call to call (a backward pass allocates nothing once warm, and the buffers a block's
// layers share stay in the core's cache). A layer works in place on current(), or writes
// d(loss)/dx into spare() and flips.
class Gradient {
 public:
  [[nodiscard]] View current() { return {buffers_[side_].data(), rows_, cols_}; }
  [[nodiscard]] ConstView current() const { return {buffers_[side_].data(), rows_, cols_}; }
  View spare(Eigen::Index rows, Eigen::Index cols);  // contents undefined
  void flip();                                       // the spare, with its shape, becomes current
  void assign(const ConstView& g);                   // copies g into current

 private:
  Eigen::VectorXf buffers_[2];
  int side_ = 0;
  Eigen::Index rows_ = 0, cols_ = 0, spare_rows_ = 0, spare_cols_ = 0;
};

struct Parameter {
  Tensor value, grad;
};

class Layer {
 public:
  virtual ~Layer() = default;
  virtual void set_blocks(int blocks, int workers) = 0;
  // `x` must stay valid until backward of the same block.
  virtual const Tensor& forward(ConstView x, int block) = 0;
  // d(loss)/dy of the block arrives in `grad`, which the layer may overwrite. Adds the
  // block's parameter gradients to the worker's partials and, when need_dx, leaves
  // d(loss)/dx in `grad`.
  virtual void backward(Gradient& grad, int block, int worker, bool need_dx) = 0;
  virtual std::vector<Parameter*> parameters() { return {}; }
  // State that is learned but not by gradient (BatchNorm's running statistics).
  virtual std::vector<Tensor*> buffers() { return {}; }
  // Adds the per-worker partials, in worker order, to Parameter::grad and clears them, for
  // the elements in range `task` of `tasks` (the ranges are reduced in parallel).
  virtual void reduce_gradients(int /*task*/, int /*tasks*/) {}
  // false: the layer sees every column at once, as block 0 on worker 0, and may share its
  // work among `pool`'s threads (set before each call).
  [[nodiscard]] virtual bool column_local() const { return true; }
  virtual void set_pool(ThreadPool& /*pool*/) {}
  virtual void set_training(bool /*training*/) {}
};

// y = W x + b, initialised as PyTorch's nn.Linear: W and b ~ U(-1/sqrt(in), 1/sqrt(in)).
// With `relu`, y = max(0, W x + b): the same as Linear then ReLU, applied while the block
// is still in cache.
class Linear final : public Layer {
 public:
  Linear(int in, int out, Rng& rng, bool relu = false);
  void set_blocks(int blocks, int workers) override;
  const Tensor& forward(ConstView x, int block) override;
  void backward(Gradient& grad, int block, int worker, bool need_dx) override;
  std::vector<Parameter*> parameters() override { return {&weight_, &bias_}; }
  void reduce_gradients(int task, int tasks) override;

 private:
  struct Block {
    const float* x = nullptr;
    Eigen::Index cols = 0;
    Tensor y;
  };
  struct Worker {
    Tensor dw, db;
  };
  Parameter weight_, bias_;
  bool relu_ = false;
  std::vector<Block> blocks_;
  std::vector<Worker> workers_;
  std::vector<float> transposed_;  // W^T packed for the backward products
};

class ReLU final : public Layer {
 public:
  void set_blocks(int blocks, int workers) override;
  const Tensor& forward(ConstView x, int block) override;
  void backward(Gradient& grad, int block, int worker, bool need_dx) override;

 private:
  std::vector<Tensor> y_;  // per block
};

// BatchNorm1d as PyTorch's: in training, each row is normalised by its mean and biased
// variance over the columns, and the running statistics move by `momentum` (the variance
// unbiased); in evaluation the running statistics normalise. Then y = gamma x^ + beta, and
// with `relu` max(0, y): BatchNorm then ReLU in one pass over the batch.
class BatchNorm final : public Layer {
 public:
  explicit BatchNorm(int features, bool relu = false, float momentum = 0.1F, float eps = 1e-5F);
  void set_blocks(int /*blocks*/, int /*workers*/) override {}
  const Tensor& forward(ConstView x, int block) override;
  void backward(Gradient& grad, int block, int worker, bool need_dx) override;
  std::vector<Parameter*> parameters() override { return {&gamma_, &beta_}; }
  std::vector<Tensor*> buffers() override { return {&running_mean_, &running_var_}; }
  [[nodiscard]] bool column_local() const override { return false; }
  void set_pool(ThreadPool& pool) override { pool_ = &pool; }
  void set_training(bool training) override { training_ = training; }

 private:
  // Row sums of f(column) over all columns, a partial per thread added in thread order.
  template <class F>
  Eigen::VectorXd row_sums(Eigen::Index cols, const F& f);
  Parameter gamma_, beta_;
  Tensor running_mean_, running_var_;
  bool relu_;
  float momentum_, eps_;
  bool training_ = true;
  ThreadPool* pool_ = nullptr;
  const float* x_ = nullptr;
  Tensor y_, dz_;
  Eigen::VectorXf mean_, inv_std_;
};

// Max and mean over each sample's `points` consecutive columns: (C, samples * points) ->
// (2C, samples), the maxima in the first C rows (PointNet's global feature, paper III-D).
class MaxMeanPool final : public Layer {
 public:
  explicit MaxMeanPool(Eigen::Index points);
  void set_blocks(int /*blocks*/, int /*workers*/) override {}
  const Tensor& forward(ConstView x, int block) override;
  void backward(Gradient& grad, int block, int worker, bool need_dx) override;
  [[nodiscard]] bool column_local() const override { return false; }
  void set_pool(ThreadPool& pool) override { pool_ = &pool; }

 private:
  ThreadPool* pool_ = nullptr;
  Eigen::Index points_;
  Eigen::Index in_cols_ = 0;
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, Eigen::Dynamic> argmax_;
  Tensor y_;
};

class Sequential {
 public:
  static constexpr Eigen::Index kBlockColumns = 512;  // 256 KB per 128-wide activation

  void add(std::unique_ptr<Layer> layer) {
    layers_.push_back(std::move(layer));
    stretches_.clear();
  }
  // `x` must stay valid until backward.
  const Tensor& forward(const Tensor& x, ThreadPool& pool);
  // Adds to the parameters' gradients; returns d(loss)/dx when need_dx (else an empty tensor).
  const Tensor& backward(const Tensor& dy, ThreadPool& pool, bool need_dx);
  [[nodiscard]] std::vector<Parameter*> parameters() const;
  [[nodiscard]] std::vector<Tensor*> buffers() const;
  void zero_grad();
  void set_training(bool training);

 private:
  // A run of column-local layers, cut into blocks, or one layer that sees every column.
  struct Stretch {
    std::size_t begin = 0, end = 0;
    bool local = true;
    int blocks = 0, workers = 0;
    Eigen::Index cols = 0, in_rows = 0;
    Tensor out;  // of a local stretch, gathered from its blocks
  };
  void split_stretches();
  const Tensor& forward_local(Stretch& s, const Tensor& x, ThreadPool& pool);
  void backward_local(Stretch& s, ThreadPool& pool, bool need_dx);
  std::vector<std::unique_ptr<Layer>> layers_;
  std::vector<Stretch> stretches_;
  const Tensor* output_ = nullptr;  // of the last forward
  Gradient whole_;                  // between stretches, every column
  std::vector<Gradient> blocks_;    // per worker, within a local stretch
  Tensor dx_, empty_;
};

// in -> [Linear(width) + ReLU] x hidden_layers -> Linear(out): the MLP of NSFP (Li et al.
// 2021), each ReLU fused into its Linear.
Sequential make_mlp(int in, int width, int hidden_layers, int out, Rng& rng);

// Copies of the parameter values (e.g. to keep the best state of an optimisation), into
// `values`, whose storage is reused.
void snapshot(const std::vector<Parameter*>& params, std::vector<Tensor>& values);
void restore(const std::vector<Parameter*>& params, const std::vector<Tensor>& values);

// Binary cross entropy on logits, PyTorch's BCEWithLogitsLoss with pos_weight per row:
// mean over all entries of -[w_r y log s(z) + (1 - y) log(1 - s(z))], computed stably.
// Writes d(loss)/d(logits) into `grad` when it is given.
double bce_with_logits(const Tensor& logits, const Tensor& targets, const Eigen::VectorXf& pos_weight, Tensor* grad);

// A versioned model file: a kind and version a loader checks, a YAML header of what the
// model was made for, and its tensors. Written atomically; a truncated file, another kind
// or another version is an Error naming the file.
struct ModelFile {
  std::string kind;
  int version = 0;
  std::string header;  // YAML text
  std::vector<Tensor> tensors;
};
void save_model(const std::filesystem::path& path, const ModelFile& model);
ModelFile load_model(const std::filesystem::path& path, const std::string& kind, int version);
// A detector's `model:` parameter, checked when the detector is made (so `validate` names it):
// empty, or an existing file; an Error naming `key` otherwise.
void check_model_param(const std::string& path, const std::string& key);
// A number of a model's YAML header, whole when `integer`; an Error naming the file and key otherwise.
double header_number(const std::filesystem::path& file, const std::string& key, const std::string& text, bool integer);

struct AdamOptions {
  float lr = 1e-3F;
  float beta1 = 0.9F, beta2 = 0.999F, eps = 1e-8F;
  float weight_decay = 0.0F;  // L2 added to the gradient (torch.optim.Adam) unless decoupled
  bool decoupled = false;     // AdamW: p *= 1 - lr * weight_decay before the step
  void validate() const;      // throws an Error naming the broken constraint
};

class Adam {
 public:
  Adam(std::vector<Parameter*> params, const AdamOptions& options);
  void step(ThreadPool* pool = nullptr);  // shares the elements among the pool's threads
  void reset();                           // forgets the moments, as a fresh optimiser

 private:
  std::vector<Parameter*> params_;
  AdamOptions o_;
  std::vector<Tensor> m_, v_;
  long t_ = 0;
};

// C = alpha op(A) op(B) + beta C, single-threaded (BLAS underneath); C must be sized.
void gemm(bool transpose_a, bool transpose_b, float alpha, ConstView a, ConstView b, float beta, Eigen::Ref<Tensor> c);
// The BLAS kernel in use (OpenBLAS's core name, e.g. "SkylakeX", "Haswell").
std::string gemm_kernel();
// y = W x + b (b may be null: no bias), and max(0, y) with `relu`: the Linear layer's
// product, y sized. Through the toolkit's own AVX2 kernel where W has a multiple of 16 rows
// and the CPU has AVX2 and FMA, unless OpenBLAS runs AVX-512 kernels (FLOWCALIB_DENSE_KERNEL
// = auto, avx2 or blas overrides; dense_kernel() says which), else through gemm.
void affine(ConstView w, const float* bias, ConstView x, bool relu, View y);
std::string dense_kernel();  // "avx2" or "blas"

}  // namespace flowcalib::nn
