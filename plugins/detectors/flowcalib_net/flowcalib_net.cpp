// Detector plugin `flowcalib_net`: the paper's dual-branch network (network.hpp), trained
// on the train split (training.hpp) and kept in the run folder as model.fcm; with `model`
// set, that file is loaded and nothing is trained.
#include <algorithm>
#include <mutex>

#include "flowcalib/config/config.hpp"
#include "flowcalib/eval/metrics.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"
#include "training.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::flowcalib_net;
using nn::Tensor;

constexpr const char* kModelKind = "flowcalib_net";
constexpr int kModelVersion = 2;  // 2: the header keeps the decision thresholds
constexpr std::array<const char*, 4> kThresholdKeys = {"threshold_global", "threshold_roll", "threshold_pitch", "threshold_yaw"};

struct Options {
  std::vector<std::string> branches = {"geometric", "learned"};
  FeatureNames features;
  int head_width = 128;
  TrainOptions train;
  double validation_fraction = 0.2;  // of the train scenes, when the dataset has no val split
  double threshold = 0.5;            // on each sigmoid output
  bool fit_thresholds = false;       // instead, each output's most accurate threshold on the val split
  int threads = 0;                   // 0: run.threads
  std::string model;                 // a trained model.fcm to load instead of training
  void validate() const;             // an Error "KEY: what is wrong" for the first broken constraint
};

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

void Options::validate() const {
  if (branches.empty()) throw Error("branches: choose geometric, learned or both");
  for (const auto& b : branches)
    if (b != "geometric" && b != "learned") throw Error("branches: '" + b + "' is not geometric or learned");
  if (has(branches, "geometric") && features.geometric.empty()) throw Error("geometric_features: name at least one feature plugin");
  if (train.batch_size < 2) throw Error("batch_size: " + std::to_string(train.batch_size) + " is below 2 (BatchNorm)");
  if (train.max_epochs < 1) throw Error("max_epochs: must be >= 1");
  if (train.patience < 1) throw Error("patience: must be >= 1");
  if (!(train.min_delta >= 0)) throw Error("min_delta: must be >= 0");
  if (!(train.lr > 0)) throw Error("lr: must be > 0");
  if (!(train.weight_decay >= 0)) throw Error("weight_decay: must be >= 0");
  if (head_width < 1) throw Error("head_width: must be >= 1");
  if (!(validation_fraction > 0 && validation_fraction < 1)) throw Error("validation_fraction: must be in (0, 1)");
  if (!(threshold > 0 && threshold < 1)) throw Error("threshold: must be in (0, 1)");
  nn::check_model_param(model, "model");
}
double sigmoid(double z) { return 1 / (1 + std::exp(-z)); }
std::string scene_of(const std::string& id) { return id.substr(0, id.rfind('/')); }

// Train scenes set aside for validation (by a hash of the scene's name) when there is no
// val split: a sample's neighbours in time never land on both sides.
void split_validation(FitContext& c, double fraction) {
  LabelledSamples train, val;
  for (std::size_t i = 0; i < c.train.samples.size(); ++i) {
    const bool held = static_cast<double>(mix(hash_string(scene_of(c.train.samples[i]->id))) >> 11) * 0x1.0p-53 < fraction;
    auto& set = held ? val : train;
    set.samples.push_back(c.train.samples[i]);
    set.truths.push_back(c.train.truths[i]);
  }
  c.train = std::move(train);
  c.validation = std::move(val);
}

class FlowCalibNet final : public Detector {
 public:
  explicit FlowCalibNet(Options o) : o_(std::move(o)) {}
  [[nodiscard]] bool reads_flow() const override { return false; }  // its feature blocks only

  [[nodiscard]] std::vector<std::string> required_features() const override {
    std::vector<std::string> out;
    if (has(o_.branches, "geometric")) out = o_.features.geometric;
    if (has(o_.branches, "learned")) out.push_back(o_.features.learned);
    return out;
  }

  void fit(const FitContext& context) override {
    pool_ = std::make_unique<ThreadPool>(o_.threads > 0 ? o_.threads : context.threads);
    if (!o_.model.empty()) {
      load(o_.model, context);
      context.log("  flowcalib_net: loaded " + o_.model + "; nothing trained");
    } else {
      train_model(context);
    }
    save(context.output_dir / "model.fcm");
  }

  [[nodiscard]] Prediction predict(const DetectorSample& sample) const override {
    const auto p_out = probabilities(sample);
    Prediction p;
    p.p_global = p_out[0];
    p.misaligned = p.p_global >= thresholds_[0];
    for (std::size_t a = 0; a < 3; ++a) {
      p.p_axis[a] = p_out[a + 1];
      p.axis_misaligned[a] = p.p_axis[a] >= thresholds_[a + 1];
      p.angle_deg[a] = std::nan(""), p.sigma_deg[a] = std::nan("");  // it says which axes, not how much
    }
    return p;
  }

 private:
  // The sigmoids of the global and the three axis outputs.
  [[nodiscard]] std::array<double, 4> probabilities(const DetectorSample& sample) const {
    Batch batch;
    const Shape& shape = net_->shape();
    if (shape.geometric) batch.geometric = scaling_.geometric.apply(geometric_input(sample, o_.features, shape));
    if (shape.learned) batch.learned = scaling_.learned.apply(learned_input(sample, o_.features, shape));
    std::lock_guard lock(mutex_);  // the network keeps its activations
    const Tensor& z = net_->forward(batch, *pool_);
    std::array<double, 4> p{};
    for (std::size_t k = 0; k < 4; ++k) p[k] = sigmoid(z(static_cast<Eigen::Index>(k), 0));
    return p;
  }

  // Each output's threshold: o_.threshold, or the most accurate one on the validation split.
  void choose_thresholds(const LabelledSamples& validation) {
    thresholds_.fill(o_.threshold);
    if (!o_.fit_thresholds) return;
    std::array<std::vector<double>, 4> scores;
    std::array<std::vector<bool>, 4> labels;
    for (std::size_t i = 0; i < validation.samples.size(); ++i) {
      const auto p = probabilities(*validation.samples[i]);
      const auto& t = validation.truths[i];
      const std::array<bool, 4> truth = {t.misaligned(), t.perturbed[0], t.perturbed[1], t.perturbed[2]};
      for (std::size_t k = 0; k < 4; ++k) scores[k].push_back(p[k]), labels[k].push_back(truth[k]);
    }
    for (std::size_t k = 0; k < 4; ++k) thresholds_[k] = best_threshold(scores[k], labels[k]);
  }

  [[nodiscard]] Shape shape_of(const DetectorSample& s) const {
    Shape shape;
    shape.geometric = has(o_.branches, "geometric");
    shape.learned = has(o_.branches, "learned");
    shape.head_width = o_.head_width;
    if (shape.geometric) shape.geometric_size = static_cast<int>(geometric_row(s, o_.features).cols());
    if (shape.learned) {
      const auto& learned = feature_block(s, o_.features.learned);
      shape.points = static_cast<int>(learned.rows());
      shape.channels = static_cast<int>(learned.cols());
    }
    return shape;
  }

  void train_model(FitContext context) {
    if (context.train.samples.empty()) throw Error("flowcalib_net: no training samples");
    if (context.validation.samples.empty()) split_validation(context, o_.validation_fraction);
    if (context.validation.samples.empty() || context.train.samples.empty())
      throw Error("flowcalib_net: too few train scenes to hold out " + std::to_string(o_.validation_fraction) +
                  " for validation; add dataset val scenes or change validation_fraction");
    long misaligned = 0;
    for (const auto& t : context.train.truths) misaligned += t.misaligned();
    const auto n = static_cast<long>(context.train.truths.size());
    if (misaligned == 0 || misaligned == n)
      throw Error("flowcalib_net: the training split has only " + std::string(misaligned ? "misaligned" : "aligned") + " samples (" +
                  std::to_string(n) + "); it needs both classes");
    const Shape shape = shape_of(*context.train.samples.front());
    Rng rng(mix(static_cast<std::uint64_t>(o_.train.seed)));
    net_ = std::make_unique<Network>(shape, rng);
    std::vector<Tensor> geometric, learned;
    for (const auto* s : context.train.samples) {
      if (shape.geometric) geometric.push_back(geometric_input(*s, o_.features, shape));
      if (shape.learned) learned.push_back(learned_input(*s, o_.features, shape));
    }
    const auto pointers = [](const std::vector<Tensor>& v) {
      std::vector<const Tensor*> out;
      for (const auto& t : v) out.push_back(&t);
      return out;
    };
    if (shape.geometric) scaling_.geometric.fit(pointers(geometric));
    if (shape.learned) scaling_.learned.fit(pointers(learned));
    const Inputs train_set = make_inputs(context.train, o_.features, shape, scaling_);
    const Inputs validation = make_inputs(context.validation, o_.features, shape, scaling_);
    context.log("  flowcalib_net: training on " + std::to_string(train_set.size()) + " samples, validating on " +
                std::to_string(validation.size()) + " (branches: " + join(o_.branches) + ")");
    report_ = train(*net_, train_set, validation, o_.train, *pool_, context.log);
    net_->set_training(false);
    choose_thresholds(context.validation);
    write_file_atomic(context.output_dir / "training.csv", report_.curve_csv);
    context.log("  flowcalib_net: " + std::to_string(report_.epochs) + " epochs, best validation loss " +
                std::to_string(report_.best_validation_loss) + " at epoch " + std::to_string(report_.best_epoch));
  }

  [[nodiscard]] std::string header() const {
    const Shape& s = net_->shape();
    ConfigNode h = ConfigNode::map();
    const auto set = [&](const char* key, const std::string& v) { h.child(key) = ConfigNode::scalar(v); };
    set("geometric_branch", s.geometric ? "true" : "false");
    set("learned_branch", s.learned ? "true" : "false");
    set("geometric_features", join(o_.features.geometric));
    set("geometric_size", std::to_string(s.geometric_size));
    set("learned_features", o_.features.learned);
    set("points", std::to_string(s.points));
    set("channels", std::to_string(s.channels));
    set("head_width", std::to_string(s.head_width));
    set("epochs", std::to_string(report_.epochs));
    set("best_epoch", std::to_string(report_.best_epoch));
    for (std::size_t k = 0; k < thresholds_.size(); ++k) set(kThresholdKeys[k], param_text(thresholds_[k]));
    return h.to_yaml();
  }

  void save(const std::filesystem::path& path) {
    nn::ModelFile m{kModelKind, kModelVersion, header(), net_->state_values()};
    for (const auto* st : {&scaling_.geometric, &scaling_.learned}) {
      m.tensors.emplace_back(st->mean);
      m.tensors.emplace_back(st->inv_std);
    }
    save_model(path, m);
  }

  // The model must have been made for what this experiment gives it: the same branches and
  // feature sizes as the samples in hand.
  void load(const std::filesystem::path& path, const FitContext& context) {
    auto m = nn::load_model(path, kModelKind, kModelVersion);
    const ConfigNode h = parse_yaml(m.header, path.string());
    const auto get = [&](const char* key) {
      const auto* n = h.find(key);
      if (!n) throw Error(path.string() + ": the model's header has no '" + key + "'");
      return n->value;
    };
    Shape got;
    got.geometric = get("geometric_branch") == "true";
    got.learned = get("learned_branch") == "true";
    const auto integer = [&](const char* key) { return static_cast<int>(nn::header_number(path, key, get(key), true)); };
    got.geometric_size = integer("geometric_size");
    got.points = integer("points");
    got.channels = integer("channels");
    got.head_width = integer("head_width");
    // Checked against a train or validation sample here; without one (a dataset with a test
    // split only), each test sample's features are checked against the model as it comes.
    const bool any = !context.train.samples.empty() || !context.validation.samples.empty();
    const auto* probe = !any ? nullptr : context.train.samples.empty() ? context.validation.samples.front() : context.train.samples.front();
    Shape want = probe ? shape_of(*probe) : got;
    want.geometric = has(o_.branches, "geometric"), want.learned = has(o_.branches, "learned");
    const auto mismatch = [&](const std::string& what, const std::string& model, const std::string& here) {
      throw Error(path.string() + ": the model was made for " + what + " " + model + ", this experiment has " + here);
    };
    if (got.geometric != want.geometric || got.learned != want.learned)
      mismatch("branches", std::string(got.geometric ? "geometric " : "") + (got.learned ? "learned" : ""), join(o_.branches));
    if (got.geometric && got.geometric_size != want.geometric_size)
      mismatch("geometric features of", std::to_string(got.geometric_size) + " values", std::to_string(want.geometric_size));
    if (got.learned && (got.points != want.points || got.channels != want.channels))
      mismatch("learned features of", std::to_string(got.points) + " x " + std::to_string(got.channels),
               std::to_string(want.points) + " x " + std::to_string(want.channels));
    Rng rng(0);
    net_ = std::make_unique<Network>(got, rng);
    if (m.tensors.size() < 4) throw Error(path.string() + ": too few tensors for a flowcalib_net model");
    const auto scale = m.tensors.end() - 4;
    scaling_.geometric = {scale[0], scale[1]};
    scaling_.learned = {scale[2], scale[3]};
    m.tensors.erase(scale, m.tensors.end());
    try {
      net_->set_state(m.tensors);
    } catch (const Error& e) {
      throw Error(path.string() + ": " + e.what());
    }
    net_->set_training(false);
    for (std::size_t k = 0; k < thresholds_.size(); ++k) thresholds_[k] = nn::header_number(path, kThresholdKeys[k], get(kThresholdKeys[k]), false);
  }

  Options o_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<Network> net_;
  Scaling scaling_;
  TrainReport report_;
  std::array<double, 4> thresholds_ = {0.5, 0.5, 0.5, 0.5};  // global, roll, pitch, yaw
  mutable std::mutex mutex_;
};

const ParamTable<Options>& table() {
  static const auto t =
      ParamTable<Options>()
          .add("branches", [](auto& o) -> auto& { return o.branches; }, "geometric, learned, or both (the ablations)")
          .add("geometric_features", [](auto& o) -> auto& { return o.features.geometric; }, "feature plugins of the geometric branch, their blocks side by side")
          .add("learned_features", [](auto& o) -> auto& { return o.features.learned; }, "feature plugin of the learned branch")
          .add("head_width", [](auto& o) -> auto& { return o.head_width; }, "hidden width of both heads")
          .add("batch_size", [](auto& o) -> auto& { return o.train.batch_size; }, "samples per step (ours: the paper gives no schedule)")
          .add("max_epochs", [](auto& o) -> auto& { return o.train.max_epochs; }, "epochs at most (ours)")
          .add("patience", [](auto& o) -> auto& { return o.train.patience; }, "early stopping: epochs without a better validation loss (ours)")
          .add("min_delta", [](auto& o) -> auto& { return o.train.min_delta; }, "early stopping: the drop that counts as better (ours)")
          .add("lr", [](auto& o) -> auto& { return o.train.lr; }, "AdamW learning rate (paper: 8e-3)")
          .add("weight_decay", [](auto& o) -> auto& { return o.train.weight_decay; }, "AdamW weight decay (paper: 1e-4)")
          .add_enum("pos_weight", [](auto& o) -> auto& { return o.train.balance_classes; }, {{false, "none"}, {true, "auto"}},
                    "BCE pos_weight: none (plain BCE, the paper's), or auto: negatives / positives of each output "
                    "on the train split (ours)")
          .add("seed", [](auto& o) -> auto& { return o.train.seed; }, "seed of the initialisation and the shuffles")
          .add("validation_fraction", [](auto& o) -> auto& { return o.validation_fraction; },
               "share of train scenes held out for early stopping when the dataset has no val split")
          .add("threshold", [](auto& o) -> auto& { return o.threshold; }, "decision threshold on each probability (0.5: paper-neutral)")
          .add("fit_thresholds", [](auto& o) -> auto& { return o.fit_thresholds; },
               "fit each output's threshold to the best accuracy on the validation split instead (ours)")
          .add("threads", [](auto& o) -> auto& { return o.threads; }, "training threads (0: run.threads)")
          .add("model", [](auto& o) -> auto& { return o.model; }, "a trained model.fcm to use instead of training");
  return t;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Detector;
  p.name = "flowcalib_net";
  p.description = "the paper's dual-branch network: PointNet over flow vectors and an MLP over geometric features";
  p.params = table().specs();
  p.make_detector = [](const Params& params) -> std::unique_ptr<Detector> {
    return std::make_unique<FlowCalibNet>(table().read(params));
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
