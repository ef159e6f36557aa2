#pragma once
// A detector's input with a known answer, without a world or a flow estimator: the exact
// flow of static points as a miscalibrated sensor measures it. For tests and benchmarks.
#include "flowcalib/rng.hpp"
#include "flowcalib/types.hpp"

namespace flowcalib {

// What a sensor rotated by R_e sees of static points while the car moves 1.2 m per step,
// turning by `yaw_rate_deg` per step, with centimetre noise on every flow vector.
DetectorSample perceived_sample(const SampleTruth& truth, double yaw_rate_deg, Rng& rng, bool with_ground);

}  // namespace flowcalib
