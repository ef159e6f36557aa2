// The NN toolkit's batch layers, loss and model files (the learned detector's parts).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"
#include "nn_helpers.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
using namespace flowcalib::nn;
using flowcalib::test::check_gradients;
using flowcalib::test::random_tensor;

TEST_CASE("BatchNorm and max + mean pooling have the gradients of their values, alone and in a PointNet") {
  Rng rng(13);
  for (const int threads : {1, 2}) {
    ThreadPool pool(threads);
    SECTION("BatchNorm in training, " + std::to_string(threads) + " threads") {
      Sequential net;
      net.add(std::make_unique<BatchNorm>(4));
      Tensor x = random_tensor(4, 9, rng);
      net.forward(x, pool);
      for (auto* p : net.parameters()) p->value = random_tensor(4, 1, rng);  // gamma, beta away from 1, 0
      check_gradients(net, x, pool);
    }
    SECTION("BatchNorm in evaluation, " + std::to_string(threads) + " threads") {
      Sequential net;
      net.add(std::make_unique<BatchNorm>(3));
      for (int i = 0; i < 5; ++i) net.forward(random_tensor(3, 20, rng), pool);  // running statistics
      net.set_training(false);
      check_gradients(net, random_tensor(3, 6, rng), pool);
    }
    SECTION("max + mean pooling, " + std::to_string(threads) + " threads") {
      Sequential net;
      net.add(std::make_unique<MaxMeanPool>(5));
      check_gradients(net, random_tensor(3, 15, rng), pool);
    }
    SECTION("a small PointNet over 1100 points, " + std::to_string(threads) + " threads") {
      // 1100 columns: three 512-column blocks before the first BatchNorm.
      Sequential net;
      net.add(std::make_unique<Linear>(3, 8, rng));
      net.add(std::make_unique<BatchNorm>(8));
      net.add(std::make_unique<ReLU>());
      net.add(std::make_unique<Linear>(8, 6, rng));
      net.add(std::make_unique<BatchNorm>(6));
      net.add(std::make_unique<ReLU>());
      net.add(std::make_unique<MaxMeanPool>(550));
      net.add(std::make_unique<Linear>(12, 2, rng));
      check_gradients(net, random_tensor(3, 1100, rng), pool, 23);
    }
  }
}

TEST_CASE("BatchNorm keeps PyTorch's running statistics and normalises by them in evaluation") {
  ThreadPool pool(1);
  Sequential net;
  net.add(std::make_unique<BatchNorm>(1));
  Tensor x(1, 4);
  x << 1, 2, 3, 6;  // mean 3, biased variance 3.5, unbiased 14/3
  const Tensor y = net.forward(x, pool);
  CHECK(y(0, 0) == Approx(-2 / std::sqrt(3.5 + 1e-5)));
  CHECK(y.mean() == Approx(0).margin(1e-6));
  const auto buffers = net.buffers();
  REQUIRE(buffers.size() == 2);
  CHECK((*buffers[0])(0, 0) == Approx(0.3));                  // 0.9 * 0 + 0.1 * 3
  CHECK((*buffers[1])(0, 0) == Approx(0.9 + 0.1 * 14 / 3.0));  // from 1
  net.set_training(false);
  Tensor one(1, 1);
  one << 0.3F;
  CHECK(net.forward(one, pool)(0, 0) == Approx(0).margin(1e-6));  // a single column is fine in evaluation
  net.set_training(true);
  CHECK_THROWS_WITH(net.forward(one, pool), Catch::Contains("more than one value per feature"));
}

TEST_CASE("a Linear over a batch of point columns is the shared per-point 1x1 convolution") {
  Rng rng(2);
  ThreadPool pool(2);
  Sequential net;
  net.add(std::make_unique<Linear>(3, 5, rng));
  const Tensor x = random_tensor(3, 1300, rng);
  const Tensor y = net.forward(x, pool);
  const auto params = net.parameters();
  for (const Eigen::Index j : {0, 511, 512, 1299}) {
    const Tensor expected = params[0]->value * x.col(j) + params[1]->value;
    CHECK((y.col(j) - expected).cwiseAbs().maxCoeff() < 1e-5);
  }
}

TEST_CASE("BCE with logits matches PyTorch's values, weights positives and stays finite") {
  Tensor z(2, 2), y(2, 2);
  z << 0, 2, -1, 100;
  y << 1, 0, 0, 0;
  const Eigen::VectorXf w = Eigen::Vector2f(3, 1);
  Tensor grad;
  const double loss = bce_with_logits(z, y, w, &grad);
  // rows weigh positives by 3 and 1: 3 log 2, log(1 + e^-1)... per entry, then the mean
  const double expected = (3 * std::log(2.0) + std::log1p(std::exp(-1.0)) + std::log1p(std::exp(2.0)) + 100.0) / 4;
  CHECK(loss == Approx(expected));
  CHECK(std::isfinite(loss));
  CHECK(grad(0, 0) == Approx(3 * (0.5 - 1) / 4));
  CHECK(grad(1, 1) == Approx(1.0 / 4).epsilon(1e-6));
  for (Eigen::Index i = 0; i < z.size() - 1; ++i) {  // finite differences (not at the saturated logit)
    Tensor up = z, down = z;
    up.data()[i] += 1e-3F;
    down.data()[i] -= 1e-3F;
    const double numeric = (bce_with_logits(up, y, w, nullptr) - bce_with_logits(down, y, w, nullptr)) / 2e-3;
    CHECK(grad.data()[i] == Approx(numeric).epsilon(1e-2));
  }
  CHECK_THROWS_WITH(bce_with_logits(z, y, Eigen::VectorXf::Ones(3), nullptr), Catch::Contains("one positive weight per row"));
}

TEST_CASE("a model file round-trips and refuses another kind, another version and truncation") {
  const auto dir = test::temp_dir("model");
  Rng rng(4);
  ModelFile m{"test_net", 3, "features: 7\nbranches: [a, b]\n", {random_tensor(3, 2, rng), random_tensor(5, 1, rng), Tensor(0, 0)}};
  const auto path = dir / "model.fcm";
  save_model(path, m);
  const auto back = load_model(path, "test_net", 3);
  CHECK(back.header == m.header);
  REQUIRE(back.tensors.size() == 3);
  CHECK(back.tensors[0] == m.tensors[0]);
  CHECK(back.tensors[1] == m.tensors[1]);
  CHECK(back.tensors[2].size() == 0);
  CHECK_THROWS_WITH(load_model(path, "other_net", 3), Catch::Contains("a model of kind 'test_net', not 'other_net'"));
  CHECK_THROWS_WITH(load_model(path, "test_net", 4), Catch::Contains("model file version 3, this build reads version 4"));
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 5);
  CHECK_THROWS_WITH(load_model(path, "test_net", 3), Catch::Contains("model.fcm: not a readable model file: truncated in tensor 2"));
  test::write(dir / "text.fcm", "hello\n");
  CHECK_THROWS_WITH(load_model(dir / "text.fcm", "test_net", 3), Catch::Contains("does not start with FLOWCALIB-MODEL"));
  CHECK_THROWS_WITH(load_model(dir / "missing.fcm", "test_net", 3), Catch::Contains("missing.fcm: cannot open"));
}

TEST_CASE("a model file with non-finite weights or a shape larger than the file is refused before allocating") {
  const auto dir = test::temp_dir("model_bad");
  Rng rng(5);
  ModelFile m{"test_net", 3, "", {random_tensor(3, 2, rng)}};
  m.tensors[0](1, 1) = std::nanf("");
  save_model(dir / "nan.fcm", m);
  CHECK_THROWS_WITH(load_model(dir / "nan.fcm", "test_net", 3), Catch::Contains("nan.fcm: not a readable model file: tensor 0 holds non-finite values"));
  // A shape of 46000 x 46000 (8 GB of floats) in a file of a few bytes: refused as truncated, no allocation.
  std::string bytes = "FLOWCALIB-MODEL\nkind test_net\nversion 3\nheader 0\ntensors 1\n";
  const std::int64_t side = 46000;
  bytes.append(reinterpret_cast<const char*>(&side), sizeof side).append(reinterpret_cast<const char*>(&side), sizeof side);
  test::write(dir / "huge.fcm", bytes);
  CHECK_THROWS_WITH(load_model(dir / "huge.fcm", "test_net", 3), Catch::Contains("truncated in tensor 0"));
}
