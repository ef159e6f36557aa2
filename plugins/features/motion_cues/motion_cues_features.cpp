// Feature plugin `motion_cues` (beyond the paper, docs/PROTOCOL.md section 5): the angles the
// sample's rigid motion and ground planes read (flowcalib/geometry/motion_cues.hpp), for a learned
// detector to weigh. 9 values, in this order:
//   0-2  translation cue: pitch, yaw (degrees), its weight sum |t'|^2 (m^2)
//   3-5  rotation-axis cue: roll, pitch (degrees), its weight sum theta^2 (rad^2)
//   6-8  ground cue: roll, pitch (degrees), the frames with a ground plane
// A cue without evidence (weight 0) reads 0 degrees. motion_geometry reads its cues from
// this block (cues_from_block).
#include "flowcalib/geometry/motion_cues.hpp"
#include "flowcalib/plugin/plugin.hpp"

namespace {

using namespace flowcalib;

class MotionCueFeatures final : public FeatureExtractor {
 public:
  explicit MotionCueFeatures(const CueOptions& o) : o_(o) {}

  [[nodiscard]] Eigen::MatrixXf extract(const DetectorSample& sample) const override { return cue_block(read_cues(sample, o_)); }

 private:
  CueOptions o_;
};

PluginDescriptor describe() {
  ParamTable<CueOptions> t;
  t.add("min_translation", [](auto& o) -> auto& { return o.min_translation; }, "steps shorter than this (m) give no translation cue")
      .add("min_rotation_deg", [](auto& o) -> auto& { return o.min_rotation_deg; }, "steps turning less give no rotation-axis cue, degrees")
      .add("fit_iterations", [](auto& o) -> auto& { return o.fit_iterations; }, "robust re-weighting rounds of the rigid fit to the flow");
  PluginDescriptor p;
  p.kind = PluginKind::Features;
  p.name = "motion_cues";
  p.description = "roll, pitch and yaw as the flow's rigid motion and the ground planes read them, with their weights (9 values)";
  p.params = t.specs();
  p.make_features = [t](const Params& params) -> std::unique_ptr<FeatureExtractor> {
    return std::make_unique<MotionCueFeatures>(t.read(params));
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
