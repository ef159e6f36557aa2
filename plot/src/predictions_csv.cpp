// predictions.csv read back through the Fast C++ CSV Parser (Debian libfccp-dev): quoted
// cells per RFC 4180, the header checked, every number parsed whole.
#define CSV_IO_NO_THREAD
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"  // its error type copies file names with strncpy
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <cmath>
#include <cstdlib>
#include <set>

#include "flowcalib/plot/plots.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

double number(const std::string& cell, const std::string& where) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size()) throw Error(where + ": '" + cell + "' is not a number");
  return v;
}

double probability(const std::string& cell, const std::string& where) {
  const double v = number(cell, where);
  if (!(v >= 0 && v <= 1)) throw Error(where + ": probability '" + cell + "' is not within 0 and 1");
  return v;
}

bool label(const std::string& cell, const std::string& where) {
  if (cell != "0" && cell != "1") throw Error(where + ": label '" + cell + "' is not 0 or 1");
  return cell == "1";
}

double finite(const std::string& cell, const std::string& where) {
  const double v = number(cell, where);
  if (!std::isfinite(v)) throw Error(where + ": angle '" + cell + "' is not finite");
  return v;
}

}  // namespace

std::vector<EvalRecord> read_predictions(const std::filesystem::path& csv) {
  std::vector<EvalRecord> out;
  try {
    io::CSVReader<20, io::trim_chars<>, io::double_quote_escape<',', '"'>> in(csv.string());
    in.read_header(io::ignore_extra_column, "id", "combination", "axis_frame", "roll_true", "pitch_true", "yaw_true", "p_global",
                   "misaligned_pred", "p_roll", "p_pitch", "p_yaw", "roll_pred", "pitch_pred", "yaw_pred", "roll_pred_deg",
                   "pitch_pred_deg", "yaw_pred_deg", "roll_sigma_deg", "pitch_sigma_deg", "yaw_sigma_deg");
    std::set<std::string> ids;
    std::string id, combination, frame, angle[3], p, called, pa[3], ca[3], deg[3], sigma[3];
    while (in.read_row(id, combination, frame, angle[0], angle[1], angle[2], p, called, pa[0], pa[1], pa[2], ca[0], ca[1], ca[2], deg[0],
                       deg[1], deg[2], sigma[0], sigma[1], sigma[2])) {
      const std::string where = csv.string() + ":" + std::to_string(in.get_file_line());
      EvalRecord r{id, {}, {}};
      r.truth.frame = frame == "lidar" ? AxisFrame::Lidar : AxisFrame::Vehicle;
      if (frame != "lidar" && frame != "vehicle") throw Error(where + ": axis_frame '" + frame + "' is not vehicle or lidar");
      for (std::size_t a = 0; a < 3; ++a) {
        r.truth.angles_deg[static_cast<Eigen::Index>(a)] = finite(angle[a], where);
        r.truth.perturbed[a] = ("+" + combination + "+").find("+" + std::string(kAxisNames[a]) + "+") != std::string::npos;
        r.prediction.p_axis[a] = probability(pa[a], where);
        r.prediction.axis_misaligned[a] = label(ca[a], where);
        r.prediction.angle_deg[a] = number(deg[a], where);
        r.prediction.sigma_deg[a] = number(sigma[a], where);
        r.prediction.observable[a] = std::isfinite(r.prediction.sigma_deg[a]);
      }
      r.prediction.p_global = probability(p, where);
      r.prediction.misaligned = label(called, where);
      if (!ids.insert(id).second) throw Error(where + ": sample '" + id + "' is in the file twice");
      out.push_back(std::move(r));
    }
  } catch (const io::error::base& e) {
    throw Error(csv.string() + ": " + e.what());
  }
  return out;
}

}  // namespace flowcalib
