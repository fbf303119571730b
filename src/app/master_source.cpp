#include <algorithm>
#include <cmath>

#include "tendril/app/loop.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {

namespace {

struct MasterRow {
  double t;
  Vec3 p;
  Eigen::Quaterniond q;
  bool clutch;
};

class CsvMaster final : public MasterSource {
 public:
  explicit CsvMaster(std::vector<MasterRow> rows) : rows_(std::move(rows)) {}

  control::MasterSample sample(double t) const override {
    control::MasterSample s;
    if (rows_.empty()) return s;
    // The last row at or before t (the first row before the file starts), by bisection.
    const auto after = std::upper_bound(rows_.begin(), rows_.end(), t,
                                        [](double tt, const MasterRow& r) { return tt < r.t; });
    const size_t i = after == rows_.begin() ? 0 : static_cast<size_t>(after - rows_.begin()) - 1;
    const MasterRow& a = rows_[i];
    if (i + 1 >= rows_.size() || t <= a.t) {
      s.X_mb_stylus = Pose{a.q.toRotationMatrix(), a.p};
      s.clutch = a.clutch && t >= rows_.front().t;
      return s;
    }
    const MasterRow& b = rows_[i + 1];
    const double u = (t - a.t) / (b.t - a.t);
    Eigen::Quaterniond qb = b.q;
    if (a.q.dot(qb) < 0.0) qb.coeffs() = -qb.coeffs();
    Eigen::Quaterniond q;
    q.coeffs() = (1.0 - u) * a.q.coeffs() + u * qb.coeffs();
    q.normalize();
    s.X_mb_stylus = Pose{q.toRotationMatrix(), (1.0 - u) * a.p + u * b.p};
    s.clutch = a.clutch;
    return s;
  }

 private:
  std::vector<MasterRow> rows_;
};

class ScriptedMaster final : public MasterSource {
 public:
  explicit ScriptedMaster(std::vector<Pose> stylus, double hold) : stylus_(std::move(stylus)), hold_(hold) {}
  // The stylus rests at the identity (where Algorithm 1 registers) for kRest seconds, then
  // steps through the targets.
  static constexpr double kRest = 0.05;

  control::MasterSample sample(double t) const override {
    control::MasterSample s;
    s.clutch = true;
    if (stylus_.empty() || t < kRest) return s;
    const auto i = static_cast<size_t>(std::floor((t - kRest) / hold_));
    s.X_mb_stylus = stylus_[std::min(i, stylus_.size() - 1)];
    return s;
  }

 private:
  std::vector<Pose> stylus_;
  double hold_;
};

}  // namespace

std::unique_ptr<MasterSource> make_csv_master(const std::string& path) {
  // The file's clutch column says "pressed: the slave does not follow"; engaged is its negation.
  std::vector<MasterRow> rows;
  for (const MasterSample& m : load_master_csv(path)) {
    rows.push_back({m.t, m.X.p, Eigen::Quaterniond(m.X.R), !m.clutch});
  }
  if (rows.empty()) throw InputError(path + ": the master motion file has no samples");
  return std::make_unique<CsvMaster>(std::move(rows));
}

std::unique_ptr<MasterSource> scripted_master(const std::vector<Pose>& targets, double hold,
                                              const Pose& X_0_slave_start,
                                              const control::MasterMappingOptions& mo) {
  if (!(hold > 0.0)) throw InputError("master.hold: must be positive");
  // Stylus poses that Algorithm 1 (tool-frame rotation, master starting at the identity) maps
  // onto each target: p_m = R_0mb^T (p_target - p_slave,0) / nu, and R_m such that
  // R_slave,0 R_t^T R_m R_t = R_target (or the base-frame form).
  std::vector<Pose> stylus;
  stylus.reserve(targets.size());
  for (const Pose& X : targets) {
    Pose s;
    s.p = mo.R_0mb.transpose() * (X.p - X_0_slave_start.p) / mo.scale;
    if (mo.fixed_orientation) {
      s.R.setIdentity();
    } else if (mo.rotation_frame == control::RotationFrame::kTool) {
      s.R = mo.R_t * (X_0_slave_start.R.transpose() * X.R) * mo.R_t.transpose();
    } else {
      s.R = mo.R_0mb.transpose() * (X.R * X_0_slave_start.R.transpose()) * mo.R_0mb;
    }
    stylus.push_back(s);
  }
  return std::make_unique<ScriptedMaster>(std::move(stylus), hold);
}

}  // namespace tendril::app
