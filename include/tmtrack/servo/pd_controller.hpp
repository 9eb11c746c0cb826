#pragma once
/// @file
/// PD control with a dead zone on one bearing angle, Cai et al. 2015, Section 3, Eq. (19):
///     F = −(Kp + Kd·s)·α   while |α| ≥ α0,   F = 0 otherwise,
/// discretised for a fixed sample time with a filtered derivative and force saturation.
///
/// Discrete form (backward Euler, sample time T, derivative filter Kd·s/(τ·s + 1)):
///     d_k = (τ·d_{k−1} + Kd·(α_k − α_{k−1})) / (τ + T)
///     u_k = −(Kp·α_k + d_k),  F_k = clamp(u_k, −F_max, F_max)  if |α_k| ≥ α0,  else F_k = 0.
/// With τ = 0 the derivative is the plain difference Kd·(α_k − α_{k−1})/T. The first sample has no previous angle,
/// so its derivative is 0 (no derivative kick). The derivative state runs inside the dead zone too, so it is
/// up to date when the angle leaves it.
///
/// Thruster accounting: each axis has two opposing thrusters (+ and −). A *firing* is one opening of a thruster
/// valve: a sample with F ≠ 0 whose sign differs from the previous sample's (the previous force was 0, of the
/// other sign, or this is the first sample). `active_steps` counts every sample with F ≠ 0, and `impulse_n_s` sums
/// |F|·T (proportional to the propellant used).

#include <cstddef>

#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// Parameters of one PD axis. Angles in radians, forces in newtons, times in seconds. The defaults suit the
/// simulated TSR approach (tsr_approach.hpp): a 20 kg robot, a 0.1 s control period.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params pd` prints them).
struct PdParams {
  double kp = 200.0;
  double kd = 1500.0;
  double dead_zone_rad = 0.01;
  double derivative_time_constant_s = 0.3;
  double max_force_n = 5.0;
  double sample_time_s = 0.1;

  void visit(FieldVisitor& v) {
    v.field("kp", kp,
            {"Proportional gain Kp, N/rad, ≥ 0. Typical 50–500: 200 N/rad = 3.5 N per degree.", "N/rad", ">= 0"});
    v.field("kd", kd,
            {"Damping (derivative) gain Kd, N·s/rad, ≥ 0. Typical 3–10 × Kp·s. With the default Kp, a 20 kg robot and "
             "the bearing α ≈ y/x, the lateral loop has damping ratio Kd/(2·√(Kp·m·x)) = 1.2 at 100 m and 2.7 at 20 m.",
             "N·s/rad", ">= 0"});
    v.field("dead_zone_rad", dead_zone_rad,
            {"Dead zone α0, radians, ≥ 0: no force while |α| < α0. 0 disables it. Typical 0.005–0.02 (0.3°–1.1°); Cai "
             "et al. choose it from the position tolerance, the propellant budget and the camera's FOV.",
             "rad", ">= 0"});
    v.field("derivative_time_constant_s", derivative_time_constant_s,
            {"Time constant τ of the derivative's first-order low-pass, seconds, ≥ 0. 0 = unfiltered. Typical 1–3 T; "
             "it smooths the tracker's pixel noise, which the derivative would otherwise amplify by 1/T.",
             "s", ">= 0"});
    v.field(
        "max_force_n", max_force_n,
        {"Saturation |F| ≤ F_max, newtons, > 0. Typical: the thrust of one cold-gas thruster, 1–20 N.", "N", "> 0"});
    v.field("sample_time_s", sample_time_s,
            {"Sample (control) period T, seconds, > 0. Typical: the camera's frame period, 0.04–0.2.", "s", "> 0"});
  }
  /// Throws `Error` naming the field (prefixed "pd."), its value and the rule.
  void validate() const;
};

/// One axis of Eq. (19). Not thread-safe.
class PdController {
 public:
  /// Throws `Error` when `params` is invalid.
  explicit PdController(const PdParams& params);

  /// The force for the angle measured in this sample (radians). A non-finite angle (no measurement, e.g. the
  /// target is lost) gives 0 and forgets the previous angle, so the next measurement has no derivative kick.
  double update(double angle_rad);

  /// Forgets the previous angle and the derivative state; keeps the thruster counts.
  void reset();

  [[nodiscard]] const PdParams& params() const { return params_; }
  /// Number of thruster firings: samples with F ≠ 0 whose sign differs from the previous sample's force (see the
  /// file comment).
  [[nodiscard]] std::size_t firings() const { return firings_; }
  /// Number of samples with F ≠ 0.
  [[nodiscard]] std::size_t active_steps() const { return active_steps_; }
  /// Σ |F|·T, N·s.
  [[nodiscard]] double impulse_n_s() const { return impulse_n_s_; }
  /// The derivative term d_k of the last sample, N (before the sign, dead zone and saturation).
  [[nodiscard]] double derivative_term() const { return derivative_; }

 private:
  PdParams params_;
  double previous_angle_ = 0.0;
  bool has_previous_ = false;
  double derivative_ = 0.0;
  int previous_sign_ = 0;  // sign of the previous force: −1, 0, +1
  std::size_t firings_ = 0;
  std::size_t active_steps_ = 0;
  double impulse_n_s_ = 0.0;
};

}  // namespace tmtrack
