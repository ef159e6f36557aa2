#pragma once
// Options of the `nsfp` flow plugin; defaults are the reference code's (Li et al. 2021,
// github.com/Lilac-Lee/Neural_Scene_Flow_Prior, optimization.py).

namespace flowcalib::nsfp {

enum class Loss { Chamfer, DistanceTransform };

struct Options {
  int points = 2048;         // points drawn from each cloud for the optimisation
  int filter_size = 128;     // MLP width
  int layer_size = 8;        // Linear + ReLU layers before the output layer
  double lr = 0.008;         // Adam
  double weight_decay = 1e-4;  // L2, added to the gradient as torch.optim.Adam does
  int max_iterations = 5000;
  int patience = 100;        // early stopping: iterations without a loss drop of min_delta
  double min_delta = 1e-4;
  double truncate = 2.0;     // squared nearest-neighbour distances >= this count as 0, m^2
  bool cycle = true;         // the backward network g and its cycle-consistency term
  Loss loss = Loss::Chamfer;
  double dt_cell = 0.2;      // distance-transform grid cell, m (loss: distance_transform)
  bool warm_start = false;   // start from the previous pair's networks when the chain continues
  int threads = 0;           // <= 0: one per usable CPU
  int seed = 1;
  int min_points = 32;       // fewer points in either cloud is an error
  void validate() const;     // an Error "KEY: what is wrong" for the first broken constraint
};

}  // namespace flowcalib::nsfp
