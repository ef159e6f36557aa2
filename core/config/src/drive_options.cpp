#include "flowcalib/config/drive_options.hpp"

#include <filesystem>

#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

const ParamTable<DriveOptions>& table() {
  static const auto instance = [] {
    ParamTable<DriveOptions> t;
    t.add("aligned_max_deg", [](auto& o) -> auto& { return o.aligned_max_deg; },
          "H0 of each axis: |angle| <= this, degrees (keep it at injection.aligned_max_deg)")
        .add("misaligned_min_deg", [](auto& o) -> auto& { return o.misaligned_min_deg; },
             "H1: |angle| >= this, degrees (keep it at injection.min_deg)")
        .add("false_alarm", [](auto& o) -> auto& { return o.false_alarm; },
             "the sequential test's chance of calling an aligned axis misaligned")
        .add("miss", [](auto& o) -> auto& { return o.miss; }, "its chance of calling a misaligned axis aligned")
        .add("tail_dof", [](auto& o) -> auto& { return o.tail_dof; },
             "Student-t degrees of freedom of the robust fusion (small: outliers weigh less)")
        .add("evidence_weight", [](auto& o) -> auto& { return o.evidence_weight; },
             "detectors without estimates: the share of each keyframe's log-odds counted (keyframes are correlated)")
        .add_enum("change_detector", [](auto& o) -> auto& { return o.change_detector; },
                  {{ChangeDetector::Glr, "glr"}, {ChangeDetector::Cusum, "cusum"}},
                  "estimates: glr (a shift's likelihood ratio over its start and size, ours) or cusum (Page's, of a "
                  "shift of change_deg); probabilities always cusum")
        .add("change_deg", [](auto& o) -> auto& { return o.change_deg; }, "the smallest knock the change detector looks for, degrees")
        .add("change_threshold", [](auto& o) -> auto& { return o.change_threshold; },
             "CUSUM alarm level, a log-likelihood ratio")
        .add("change_clip", [](auto& o) -> auto& { return o.change_clip; },
             "one keyframe adds at most this to the CUSUM (one outlier cannot raise an alarm)")
        .add("change_min_keyframes", [](auto& o) -> auto& { return o.change_min_keyframes; },
             "keyframes of evidence in a segment before it decides or watches for a change")
        .add("calibration", [](auto& o) -> auto& { return o.calibration; },
             "a drive_model.yaml (one fitted on real drives of the car, say) whose floor, correlation and prior the stage "
             "takes, rather than fitting them on the run's validation scenes or reading those beside a loaded model "
             "(\"\": none)");
    return t;
  }();
  return instance;
}

}  // namespace

void DriveOptions::validate() const {
  if (!(0 <= aligned_max_deg && aligned_max_deg < misaligned_min_deg))
    throw Error("aligned_max_deg: needs 0 <= aligned_max_deg < misaligned_min_deg");
  if (!(0 < false_alarm && false_alarm < 0.5)) throw Error("false_alarm: must lie in (0, 0.5)");
  if (!(0 < miss && miss < 0.5)) throw Error("miss: must lie in (0, 0.5)");
  if (!(tail_dof > 0)) throw Error("tail_dof: must be > 0");
  if (!(evidence_weight > 0)) throw Error("evidence_weight: must be > 0");
  if (!(change_deg > 0)) throw Error("change_deg: must be > 0");
  if (!(change_threshold > 0)) throw Error("change_threshold: must be > 0");
  if (!(change_clip > 0)) throw Error("change_clip: must be > 0");
  if (change_min_keyframes < 1) throw Error("change_min_keyframes: must be >= 1");
  if (!calibration.empty() && !std::filesystem::is_regular_file(calibration)) throw Error("calibration: " + calibration + ": no such file");
}

DriveOptions drive_options(const Params& params) { return table().read(params); }

std::vector<ParamSpec> drive_param_specs() { return table().specs(); }

}  // namespace flowcalib
