#pragma once
// Which of the synthetic world's sensor presets took a sweep, told from its beams: in the
// sensor frame every return of one beam lies at that beam's elevation, whatever it hits
// (docs/SYNTHETIC_WORLD.md, "Telling the sensor from its sweeps"). `flowcalib detect`
// picks the shipped model of that preset.
#include <optional>
#include <vector>

#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// What sweeps show of their LiDAR's beams. The spacing and the top are read from returns
// 5 m away or more above -8 degrees, where the lasers' offsets from the sensor's origin
// blur elevations least (below, beams meet the ground a few metres away).
struct BeamPattern {
  int rings = 0;             // distinct ring numbers the files give; 0 where they give none
  double spacing_deg = 0;    // the median angle between neighbouring beams (0: fewer than 3 beams seen)
  double highest_deg = 0;    // the elevation 0.1 % of those returns lie above
  std::size_t returns = 0;   // returns the two figures rest on
};
BeamPattern beam_pattern(const std::vector<PointCloud>& sweeps);

// The preset whose beams are like the pattern: ring count equal where the files give
// rings, spacing within a factor 1.65, highest beam within 3 degrees; of several, the
// closest. None when no preset is alike, or the pattern rests on fewer than 500 returns.
std::optional<SensorPreset> matching_preset(const BeamPattern& pattern);

}  // namespace flowcalib
