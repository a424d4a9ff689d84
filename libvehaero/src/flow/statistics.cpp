#include "vehaero/flow/statistics.hpp"

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>

#include "vehaero/core/error.hpp"
#include "vehaero/fv/operators.hpp"

namespace vehaero::flow {

FlowIntegrator::FlowIntegrator(const fv::Geometry& geometry)
    : geometry_(geometry), grad_u_("flow_integrals::grad_u", static_cast<std::size_t>(geometry.num_nodes)) {}

FlowIntegrals FlowIntegrator::evaluate(const fv::VectorField& velocity, const fv::ScalarField& nu_sgs,
                                       Real kinematic_viscosity, const Communicator& comm) {
  fv::least_squares_gradient(geometry_, velocity, grad_u_);
  const fv::VectorField u = velocity;
  const fv::TensorField gu = grad_u_;
  const fv::ScalarField vol = geometry_.volume, sgs = nu_sgs;
  const bool has_sgs = nu_sgs.extent(0) > 0;
  // Per node: V, V |u|^2/2, V u (3), V |omega|^2/2, V S:S, V nu_sgs S:S.
  std::vector<double> sums(8, 0.0);
  for (int q = 0; q < 8; ++q) {
    Real acc = 0;
    Kokkos::parallel_reduce(
        "flow::integrals", Kokkos::RangePolicy<fv::ExecSpace>(0, geometry_.num_owned),
        KOKKOS_LAMBDA(Index n, Real & a) {
          const Real v = vol(n);
          switch (q) {
            case 0:
              a += v;
              break;
            case 1:
              a += 0.5 * v * (u(n, 0) * u(n, 0) + u(n, 1) * u(n, 1) + u(n, 2) * u(n, 2));
              break;
            case 2:
            case 3:
            case 4:
              a += v * u(n, q - 2);
              break;
            case 5: {
              // gu(n, i, j) = d u_i / d x_j
              const Real wx = gu(n, 2, 1) - gu(n, 1, 2), wy = gu(n, 0, 2) - gu(n, 2, 0),
                         wz = gu(n, 1, 0) - gu(n, 0, 1);
              a += 0.5 * v * (wx * wx + wy * wy + wz * wz);
              break;
            }
            default: {
              Real ss = 0;
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                  const Real s = 0.5 * (gu(n, i, j) + gu(n, j, i));
                  ss += s * s;
                }
              a += v * ss * (q == 6 ? 1.0 : (has_sgs ? sgs(n) : 0.0));
            }
          }
        },
        acc);
    sums[static_cast<std::size_t>(q)] = acc;
  }
  comm.sum_in_place(sums);
  FlowIntegrals r;
  r.volume = sums[0];
  require(r.volume > 0, "flow integrals: the domain has no volume");
  r.kinetic_energy = sums[1] / r.volume;
  r.mean_velocity = Vec3(sums[2], sums[3], sums[4]) / r.volume;
  r.enstrophy = sums[5] / r.volume;
  r.dissipation = 2 * kinematic_viscosity * sums[6] / r.volume;
  r.subgrid_dissipation = 2 * sums[7] / r.volume;
  return r;
}

namespace {
constexpr int kSums = 11;  // V, V u_i (3), V u_i u_j (6: xx yy zz xy xz yz), V nu_sgs
}

PlaneStatistics::PlaneStatistics(const std::vector<Real>& plane_coordinates,
                                 const std::vector<Real>& owned_coordinates, int axis)
    : axis_(axis) {
  require(axis >= 0 && axis <= 2, "plane statistics: axis {} is not 0, 1 or 2", axis);
  require(!plane_coordinates.empty(), "plane statistics: no nodes");
  std::vector<Real> sorted = plane_coordinates;
  std::sort(sorted.begin(), sorted.end());
  const Real tolerance = 1e-9 * std::max(sorted.back() - sorted.front(), Real(1e-300));
  for (const Real x : sorted)
    if (planes_.empty() || x - planes_.back() > tolerance) planes_.push_back(x);
  node_plane_.reserve(owned_coordinates.size());
  for (const Real x : owned_coordinates) {
    auto it = std::lower_bound(planes_.begin(), planes_.end(), x - tolerance);
    require(it != planes_.end() && std::abs(*it - x) <= tolerance,
            "plane statistics: a node at coordinate {} is on no plane of the domain", x);
    node_plane_.push_back(static_cast<Index>(it - planes_.begin()));
  }
  sums_.assign(planes_.size() * (kSums + 1), 0.0);
  for (const Index p : node_plane_) sums_[static_cast<std::size_t>(p) * (kSums + 1) + kSums] += 1;
}

void PlaneStatistics::sample(const fv::Geometry& geometry, const fv::VectorField& velocity,
                             const fv::ScalarField& nu_sgs) {
  require(static_cast<Index>(node_plane_.size()) == geometry.num_owned,
          "plane statistics: made for {} owned nodes, the geometry has {}", node_plane_.size(),
          geometry.num_owned);
  const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), velocity);
  const auto vol = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.volume);
  const bool has_sgs = nu_sgs.extent(0) > 0;
  auto sgs = Kokkos::create_mirror_view(nu_sgs);
  if (has_sgs) Kokkos::deep_copy(sgs, nu_sgs);
  for (std::size_t n = 0; n < node_plane_.size(); ++n) {
    const auto k = static_cast<Index>(n);
    double* s = &sums_[static_cast<std::size_t>(node_plane_[n]) * (kSums + 1)];
    const double v = vol(k), a = u(k, 0), b = u(k, 1), c = u(k, 2);
    s[0] += v;
    s[1] += v * a;
    s[2] += v * b;
    s[3] += v * c;
    s[4] += v * a * a;
    s[5] += v * b * b;
    s[6] += v * c * c;
    s[7] += v * a * b;
    s[8] += v * a * c;
    s[9] += v * b * c;
    s[10] += has_sgs ? v * sgs(k) : 0.0;
  }
  ++samples_;
}

std::vector<std::string> PlaneStatistics::column_names() {
  return {"coordinate", "u", "v", "w", "uu", "vv", "ww", "uv", "uw", "vw", "nu_sgs", "nodes"};
}

std::vector<std::vector<double>> PlaneStatistics::rows(const Communicator& comm) const {
  std::vector<double> total = sums_;
  comm.sum_in_place(total);
  std::vector<std::vector<double>> out;
  for (std::size_t p = 0; p < planes_.size(); ++p) {
    const double* s = &total[p * (kSums + 1)];
    const double v = s[0] > 0 ? s[0] : 1.0;  // no sample yet: zeros
    const double mu = s[1] / v, mv = s[2] / v, mw = s[3] / v;
    out.push_back({planes_[p], mu, mv, mw, s[4] / v - mu * mu, s[5] / v - mv * mv, s[6] / v - mw * mw,
                   s[7] / v - mu * mv, s[8] / v - mu * mw, s[9] / v - mv * mw, s[10] / v, s[kSums]});
  }
  return out;
}

}  // namespace vehaero::flow
