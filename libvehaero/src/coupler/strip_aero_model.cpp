#include "vehaero/coupler/strip_aero_model.hpp"

#include <cstring>
#include <istream>
#include <ostream>

#include "vehaero/core/error.hpp"

namespace vehaero::coupler {
namespace {
constexpr char kMagic[8] = {'V', 'A', 'S', 'T', 'R', 'P', '0', '1'};
}

void StripAeroModel::initialize(const VehicleMotion& motion) {
  states_ = model_.steady(motion);
  loads_.clear();
  for (const auto& s : states_) loads_.push_back(s.steady);
  sum();
}

void StripAeroModel::advance(const VehicleMotion& m, double dt) {
  require(dt > 0, "strip model: the step must be positive (got {})", dt);
  require(loads_.size() == static_cast<std::size_t>(model_.count()),
          "strip model: advance before initialize");
  states_ = model_.steady(m);
  for (int k = 0; k < model_.count(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    loads_[uk] = model_.lag_step(k, loads_[uk], states_[uk].steady, states_[uk].air.speed, dt);
  }
  sum();
}

void StripAeroModel::sum() {
  total_ = AeroLoads{};
  for (const auto& l : loads_) {
    total_.force += l.force;
    total_.moment += l.moment;
  }
}

void StripAeroModel::save_state(std::ostream& out) const {
  out.write(kMagic, sizeof kMagic);
  const long long n = static_cast<long long>(loads_.size());
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(loads_.data()),
            static_cast<std::streamsize>(n * sizeof(AeroLoads)));
  require(static_cast<bool>(out), "strip model checkpoint: cannot write");
}

void StripAeroModel::restore_state(std::istream& in) {
  char magic[sizeof kMagic];
  in.read(magic, sizeof magic);
  require(in && std::memcmp(magic, kMagic, sizeof magic) == 0, "not a checkpoint of the strip model");
  long long n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  require(in && n == model_.count(), "strip model checkpoint of {} slices, this model has {}", n,
          model_.count());
  loads_.resize(static_cast<std::size_t>(n));
  in.read(reinterpret_cast<char*>(loads_.data()), static_cast<std::streamsize>(n * sizeof(AeroLoads)));
  require(static_cast<bool>(in), "strip model checkpoint: truncated");
  states_.clear();
  sum();
}

}  // namespace vehaero::coupler
