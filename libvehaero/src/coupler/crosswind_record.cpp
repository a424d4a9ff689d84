#include "vehaero/coupler/crosswind_record.hpp"

#include <array>

#include <fmt/format.h>

namespace vehaero::coupler {
namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;  // rad -> deg, for files people read
const std::array<const char*, vehicle::wheel_count> kWheelNames = {"FL", "FR", "ML", "MR", "RL", "RR"};
}  // namespace

std::vector<std::string> crosswind_columns() {
  std::vector<std::string> c = {"t",
                                "X",
                                "Y",
                                "psi_deg",
                                "psi_dot_deg_s",
                                "U",
                                "V",
                                "delta_deg",
                                "A_deg",
                                "F_d",
                                "eps",
                                "driver_active",
                                "beta_w_deg",
                                "V_R",
                                "V_cw",
                                "Fx",
                                "Fy",
                                "Fz",
                                "Mx",
                                "My",
                                "Mz"};
  for (const char* w : kWheelNames)
    for (const char* q : {"Fz_", "alpha_deg_", "Fx_", "Fy_"}) c.push_back(std::string(q) + w);
  return c;
}

void crosswind_row(double t, const vehicle::TruckModel& truck, const aero::RelativeAir& air, double crosswind,
                   const AeroLoads& loads, std::vector<double>& row) {
  const auto& st = truck.state();
  const auto& rep = truck.report();
  row.clear();
  for (double v : {t,
                   st.X,
                   st.Y,
                   st.yaw * kDeg,
                   st.yaw_rate * kDeg,
                   st.U,
                   st.V,
                   rep.delta * kDeg,
                   st.A * kDeg,
                   rep.driver_force,
                   rep.deviation,
                   rep.driver_active ? 1.0 : 0.0,
                   air.beta_w * kDeg,
                   air.speed,
                   crosswind,
                   loads.force.x(),
                   loads.force.y(),
                   loads.force.z(),
                   loads.moment.x(),
                   loads.moment.y(),
                   loads.moment.z()})
    row.push_back(v);
  for (const auto& w : rep.wheels)
    for (double v : {w.Fz, w.slip_angle * kDeg, w.Fx, w.Fy}) row.push_back(v);
}

std::vector<std::string> crosswind_comments(const std::string& first_line) {
  return {first_line,
          "SI units; angles in degrees (psi, psi_dot, delta, A, beta_w, alpha), A = steering-wheel angle",
          "loads Fx..Mz: aerodynamic, about the CG in body axes (x forward, y left, z up); "
          "wheels FL FR ML MR RL RR: Fz load, alpha slip angle, Fx Fy in wheel axes"};
}

void CrosswindPeaks::offer(const vehicle::TruckState& st, const AeroLoads& loads, double t) {
  Y.offer(st.Y, t);
  yaw.offer(st.yaw, t);
  yaw_rate.offer(st.yaw_rate, t);
  A.offer(st.A, t);
  Fy.offer(loads.force.y(), t);
  Mz.offer(loads.moment.z(), t);
}

std::string CrosswindPeaks::toml() const {
  return fmt::format("peak_deviation_Y = {:.6f}\npeak_deviation_t = {:.4f}\n", Y.value, Y.time) +
         fmt::format("peak_yaw_deg = {:.6f}\npeak_yaw_t = {:.4f}\n", yaw.value * kDeg, yaw.time) +
         fmt::format("peak_yaw_rate_deg_s = {:.6f}\npeak_yaw_rate_t = {:.4f}\n", yaw_rate.value * kDeg,
                     yaw_rate.time) +
         fmt::format("peak_steering_wheel_deg = {:.6f}\npeak_steering_wheel_t = {:.4f}\n", A.value * kDeg,
                     A.time) +
         fmt::format("peak_side_force_N = {:.3f}\npeak_side_force_t = {:.4f}\n", Fy.value, Fy.time) +
         fmt::format("peak_yaw_moment_Nm = {:.3f}\npeak_yaw_moment_t = {:.4f}\n", Mz.value, Mz.time);
}

}  // namespace vehaero::coupler
