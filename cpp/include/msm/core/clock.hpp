#pragma once
/// @file The one clock of a control loop: every stage gets it when built and none keeps a
/// copy of its numbers.
#include <cmath>
#include <limits>

#include "msm/core/check.hpp"

namespace msm {

/// Time base of a cell. The controller's model makes `rho` steps of `dt` per control
/// period (period = rho dt, thesis 3.1.3: dt = 1.5 ms, rho = 20, 30 ms). A model or a
/// plant that is unstable at dt takes `*_substeps` steps per dt; the period does not
/// change. Immutable once built: a derived number (period, steps per period) can never
/// disagree with another stage's.
class ControlClock {
 public:
  /// Throws std::invalid_argument naming controller.dt / controller.rho / the sub-steps.
  ControlClock(double dt = 1.5e-3, int rho = 20, int model_substeps = 1, int plant_substeps = 1)
      : dt_(dt), rho_(rho), model_sub_(model_substeps), plant_sub_(plant_substeps) {
    MSM_CHECK_ARG(std::isfinite(dt) && dt > 0, "controller.dt must be a number > 0 s, got ", dt);
    MSM_CHECK_ARG(rho >= 1, "controller.rho must be an integer >= 1, got ", rho);
    MSM_CHECK_ARG(model_substeps >= 1, "model sub-steps must be >= 1, got ", model_substeps);
    MSM_CHECK_ARG(plant_substeps >= 1, "plant sub-steps must be >= 1, got ", plant_substeps);
  }
  double dt() const { return dt_; }                      ///< controller model step, s
  int rho() const { return rho_; }                       ///< model steps of dt per period
  double period() const { return rho_ * dt_; }           ///< control period, s
  int model_substeps() const { return model_sub_; }      ///< model steps per dt
  double model_dt() const { return dt_ / model_sub_; }   ///< the twin's time step, s
  int model_steps() const { return rho_ * model_sub_; }  ///< twin steps per period
  int plant_substeps() const { return plant_sub_; }      ///< simulated plant steps per dt
  double plant_dt() const { return dt_ / plant_sub_; }   ///< the simulated plant's time step, s
  int plant_steps() const { return rho_ * plant_sub_; }  ///< plant steps per period
  /// Start time of period h, s.
  double time(long h) const { return static_cast<double>(h) * period(); }
  /// Number of whole periods in `duration` (s): rounded, >= 0.
  long periods_in(double duration) const { return std::lround(duration / period()); }

 private:
  double dt_;
  int rho_, model_sub_, plant_sub_;
};

}  // namespace msm
