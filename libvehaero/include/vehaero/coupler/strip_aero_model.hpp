#pragma once
// The strip model (aero/strip_model.hpp) as the aerodynamic side of a coupled run: per slice the
// steady loads at its own station and yaw angle, each lagging behind with its identified lag.
#include <iosfwd>
#include <vector>

#include "vehaero/aero/strip_model.hpp"
#include "vehaero/coupler/models.hpp"

namespace vehaero::coupler {

class StripAeroModel final : public AerodynamicModel {
 public:
  explicit StripAeroModel(aero::StripAerodynamics model) : model_(std::move(model)) {}
  /// Starts with every slice at its steady loads (a vehicle that has run long in the wind it sees).
  void initialize(const VehicleMotion& motion) override;
  AeroLoads loads() const override { return total_; }
  /// The steady loads at the new motion, then one lag step of dt per slice.
  void advance(const VehicleMotion& motion_at_new_time, double dt) override;
  std::string name() const override { return "strip model"; }
  bool can_checkpoint() const override { return true; }
  void save_state(std::ostream& out) const override;
  void restore_state(std::istream& in) override;

  /// Each slice's loads (about the CG, body axes) and steady state of the last evaluation.
  const std::vector<AeroLoads>& slice_loads() const { return loads_; }
  const std::vector<aero::StripSliceState>& slice_states() const { return states_; }
  const aero::StripAerodynamics& model() const { return model_; }

 private:
  void sum();
  aero::StripAerodynamics model_;
  std::vector<aero::StripSliceState> states_;
  std::vector<AeroLoads> loads_;
  AeroLoads total_;
};

}  // namespace vehaero::coupler
