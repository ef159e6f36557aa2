#include <catch2/catch.hpp>

#include <cstdlib>

#include "flowcalib/nn/chamfer.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"
#include "nn_helpers.hpp"

using namespace flowcalib;
using namespace flowcalib::nn;
using flowcalib::test::check_gradients;
using flowcalib::test::random_tensor;


TEST_CASE("Linear and ReLU gradients match finite differences, alone and as a network") {
  Rng rng(3);
  const Tensor x = random_tensor(3, 7, rng);
  for (const int threads : {1, 2}) {
    ThreadPool pool(threads);
    SECTION("Linear, " + std::to_string(threads) + " threads") {
      Sequential net;
      net.add(std::make_unique<Linear>(3, 4, rng));
      check_gradients(net, x, pool);
    }
    SECTION("Linear + ReLU, " + std::to_string(threads) + " threads") {
      Sequential net;
      net.add(std::make_unique<Linear>(3, 6, rng));
      net.add(std::make_unique<ReLU>());
      check_gradients(net, x, pool);
    }
    SECTION("an NSFP-shaped MLP, " + std::to_string(threads) + " threads") {
      auto net = make_mlp(3, 16, 3, 3, rng);
      check_gradients(net, x, pool);
    }
  }
}

TEST_CASE("Linear's products are those of plain matrix algebra, on every shape the kernels cut") {
  if (const char* chosen = std::getenv("FLOWCALIB_DENSE_KERNEL")) CHECK(dense_kernel() == std::string(chosen));
  Rng rng(5);
  ThreadPool pool(2);
  const auto near = [](const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
    return (got - want).cwiseAbs().maxCoeff() <= 1e-5 * (1.0 + want.cwiseAbs().maxCoeff());
  };
  // Output widths the kernels take (16, 48) and leave to BLAS (3); 1 to 600 columns: partial
  // tiles, partial chunks, two blocks; with and without the ReLU.
  for (const bool relu : {true, false})
  for (const int out : {3, 16, 48})
    for (const int in : {3, 17, 128})
      for (const Eigen::Index cols : {1, 5, 7, 13, 100, 600}) {
        INFO(in << " -> " << out << ", " << cols << " columns, ReLU " << relu);
        Sequential net;
        net.add(std::make_unique<Linear>(in, out, rng, relu));
        const Tensor x = random_tensor(in, cols, rng), dy = random_tensor(out, cols, rng);
        const Eigen::MatrixXd w = net.parameters()[0]->value.cast<double>(), b = net.parameters()[1]->value.cast<double>();
        const Eigen::MatrixXd z = (w * x.cast<double>()).colwise() + b.col(0);
        CHECK(near(net.forward(x, pool).cast<double>(), relu ? Eigen::MatrixXd(z.cwiseMax(0.0)) : z));
        net.zero_grad();
        const Eigen::MatrixXd dz = relu ? Eigen::MatrixXd((z.array() > 0).select(dy.cast<double>(), 0.0)) : dy.cast<double>();
        CHECK(near(net.backward(dy, pool, true).cast<double>(), w.transpose() * dz));
        CHECK(near(net.parameters()[0]->grad.cast<double>(), dz * x.cast<double>().transpose()));
        CHECK(near(net.parameters()[1]->grad.cast<double>(), dz.rowwise().sum()));
        net.zero_grad();  // the first layer of a network: no d(loss)/dx, the same weight gradients
        CHECK(net.backward(dy, pool, false).size() == 0);
        CHECK(near(net.parameters()[0]->grad.cast<double>(), dz * x.cast<double>().transpose()));
        CHECK(near(net.parameters()[1]->grad.cast<double>(), dz.rowwise().sum()));
      }
  const Tensor w = random_tensor(16, 4, rng), x = random_tensor(5, 2, rng);
  Tensor y(16, 2);
  CHECK_THROWS_WITH(affine(ConstView(w.data(), 16, 4), nullptr, ConstView(x.data(), 5, 2), false, View(y.data(), 16, 2)),
                    Catch::Contains("shapes do not match"));
}

TEST_CASE("Linear is initialised as PyTorch's: U(-1/sqrt(in), 1/sqrt(in)), seeded") {
  Rng a(11), b(11);
  auto net = make_mlp(3, 128, 7, 3, a);
  auto same = make_mlp(3, 128, 7, 3, b);
  const auto params = net.parameters();
  REQUIRE(params.size() == 16);  // 8 Linear layers, weight and bias each
  CHECK(params[0]->value.rows() == 128);
  CHECK(params[0]->value.cols() == 3);
  CHECK(params[0]->value.cwiseAbs().maxCoeff() <= 1 / std::sqrt(3.0F));
  CHECK(params[0]->value.cwiseAbs().maxCoeff() > 0.9F / std::sqrt(3.0F));
  CHECK(params[2]->value.cwiseAbs().maxCoeff() <= 1 / std::sqrt(128.0F));
  CHECK(std::abs(params[2]->value.mean()) < 0.002F);
  for (std::size_t i = 0; i < params.size(); ++i) CHECK(params[i]->value == same.parameters()[i]->value);
}

TEST_CASE("Adam and AdamW take torch.optim's steps") {
  Parameter p;
  p.value = Tensor::Constant(1, 1, 2.0F);
  p.grad = Tensor::Constant(1, 1, 0.5F);
  SECTION("Adam with L2 decay: the first step moves every parameter by lr") {
    Adam adam({&p}, {.lr = 0.1F, .weight_decay = 0.01F});
    adam.step();
    CHECK(p.value(0, 0) == Approx(1.9).epsilon(1e-5));
    p.grad(0, 0) = 0.5F;
    adam.step();  // m = 0.9*0.52 + 0.1*0.519, v likewise: the step stays lr
    CHECK(p.value(0, 0) == Approx(1.8).epsilon(1e-4));
  }
  SECTION("AdamW decays the value, not the gradient") {
    Adam adam({&p}, {.lr = 0.1F, .weight_decay = 0.5F, .decoupled = true});
    adam.step();
    CHECK(p.value(0, 0) == Approx(2.0 * (1 - 0.05) - 0.1).epsilon(1e-5));
  }
  SECTION("a broken option names its constraint") {
    CHECK_THROWS_WITH(Adam({&p}, {.lr = 0}), Catch::Contains("lr must be > 0"));
    CHECK_THROWS_WITH(Adam({&p}, {.beta2 = 1.0F}), Catch::Contains("beta2"));
  }
}

TEST_CASE("Adam's step shared among threads gives the numbers of one thread") {
  Rng rng(4);
  const auto net = make_mlp(3, 40, 2, 3, rng);  // tensors of 3 to 1600 values: uneven cuts
  std::vector<Tensor> start;
  snapshot(net.parameters(), start);
  const auto run = [&](ThreadPool* pool) {
    restore(net.parameters(), start);
    Adam adam(net.parameters(), {.lr = 0.01F, .weight_decay = 1e-3F});
    Rng grads(8);
    for (int step = 0; step < 5; ++step) {
      for (auto* p : net.parameters()) p->grad = random_tensor(p->value.rows(), p->value.cols(), grads);
      adam.step(pool);
    }
    std::vector<Tensor> out;
    snapshot(net.parameters(), out);
    return out;
  };
  ThreadPool three(3);
  const auto alone = run(nullptr), shared = run(&three);
  for (std::size_t i = 0; i < alone.size(); ++i) CHECK(shared[i] == alone[i]);
  CHECK(alone[0] != start[0]);
}

TEST_CASE("an MLP fits a smooth function, the same on each run with the same thread count") {
  const auto fit = [](int threads) {
    Rng rng(5);
    ThreadPool pool(threads);
    auto net = make_mlp(3, 32, 2, 3, rng);
    const Tensor x = random_tensor(3, 256, rng);
    const Tensor target = (x.array() * 1.5F).sin().matrix();
    Adam adam(net.parameters(), {.lr = 0.01F});
    double loss = 0;
    for (int it = 0; it < 400; ++it) {
      net.zero_grad();
      const Tensor diff = net.forward(x, pool) - target;
      loss = diff.squaredNorm() / static_cast<double>(diff.size());
      net.backward(2.0F * diff / static_cast<float>(diff.size()), pool, false);
      adam.step();
    }
    return std::pair{loss, net.parameters()[0]->value};
  };
  const auto [loss, w] = fit(2);
  CHECK(loss < 0.01);
  const auto [loss2, w2] = fit(2);
  CHECK(loss2 == loss);
  CHECK(w2 == w);
}

TEST_CASE("the thread pool runs every task once and passes on a task's exception") {
  ThreadPool pool(2);
  std::vector<int> hits(37, 0);
  pool.run(37, [&](int t) { ++hits[static_cast<std::size_t>(t)]; });
  CHECK(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }));
  CHECK_THROWS_WITH(pool.run(4, [](int t) { if (t == 3) throw Error("task 3 failed"); }), "task 3 failed");
  pool.run(2, [&](int t) { hits[static_cast<std::size_t>(t)] = 5; });  // still usable
  CHECK(hits[1] == 5);
  CHECK(block_range(10, 3, 0) == std::pair<long, long>{0, 4});
  CHECK(block_range(10, 3, 2) == std::pair<long, long>{7, 10});
}

TEST_CASE("the Chamfer and distance-transform losses have the gradients of their values") {
  Rng rng(9);
  Matrix3X y(3, 300);
  for (Eigen::Index i = 0; i < y.cols(); ++i) y.col(i) << rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-0.5, 0.5);
  Tensor x = (y.leftCols(200).array() + 0.15).cast<float>().matrix();  // near y, inside the truncation
  ThreadPool pool(2);
  const ChamferTarget chamfer(y, 2.0);
  const DistanceTransformTarget transform(y, 2.0, 0.05);
  for (const FitLoss* loss : {static_cast<const FitLoss*>(&chamfer), static_cast<const FitLoss*>(&transform)}) {
    Tensor dx, scratch;
    const double value = loss->loss(x, dx, pool);
    CHECK(value > 0);
    // Both are piecewise smooth (a nearest neighbour switches, a grid cell ends): a
    // difference that straddles a seam may disagree, so nearly all, not all, must match.
    int checked = 0, agree = 0;
    for (Eigen::Index i = 0; i < x.size(); i += 7, ++checked) {
      const float saved = x.data()[i];
      const float eps = 2e-4F;
      x.data()[i] = saved + eps;
      const double up = loss->loss(x, scratch, pool);
      x.data()[i] = saved - eps;
      const double down = loss->loss(x, scratch, pool);
      x.data()[i] = saved;
      const double numeric = (up - down) / (2 * eps);
      agree += std::abs(dx.data()[i] - numeric) <= 2e-5 + 0.05 * std::abs(numeric) ? 1 : 0;
    }
    CHECK(agree >= 0.95 * checked);
  }
  // Zero where x sits on y; the grid's squared distance is within a cell of the exact one.
  Tensor on_y = y.cast<float>(), dx;
  CHECK(chamfer.loss(on_y, dx, pool) == Approx(0).margin(1e-9));
  const Tensor off = (y.array() + 0.3).cast<float>().matrix();
  const double exact = chamfer.loss(off, dx, pool);
  const double ratio = transform.loss(off, dx, pool) / exact;  // one-sided: about half the two-sided sum
  CHECK(ratio > 0.3);
  CHECK(ratio < 0.7);
  CHECK_THROWS_WITH(DistanceTransformTarget(y, 2.0, 0.001), Catch::Contains("use a larger cell"));
  Matrix3X far = y;
  far.col(0) *= 1e30;  // coordinates past any integer cell count: refused, not overflowed
  CHECK_THROWS_WITH(DistanceTransformTarget(far, 2.0, 0.05), Catch::Contains("use a larger cell"));
}

TEST_CASE("the Chamfer loss bounded by its last call's neighbours answers as a fresh one") {
  Rng rng(12);
  Matrix3X y(3, 500);
  for (Eigen::Index i = 0; i < y.cols(); ++i) y.col(i) << rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-1, 1);
  Tensor x = (y.leftCols(400).array() + 0.2).cast<float>().matrix();
  x.col(7) << 30.0F, 0.0F, 0.0F;  // beyond the truncation: no neighbour on either side
  ThreadPool pool(2);
  const ChamferTarget tracking(y, 2.0);
  Tensor dx, fresh_dx;
  for (int call = 0; call < 4; ++call) {  // the cloud moves as a fit moves it, by more each call
    x.topRows(2).array() += 0.05F * static_cast<float>(call) * x.row(2).array().sin().replicate(2, 1);
    const double value = tracking.loss(x, dx, pool);
    CHECK(value == ChamferTarget(y, 2.0).loss(x, fresh_dx, pool));
    CHECK(dx == fresh_dx);
  }
  ThreadPool one(1);
  CHECK(tracking.loss(x, dx, one) == Approx(ChamferTarget(y, 2.0).loss(x, fresh_dx, pool)).epsilon(1e-12));
}
