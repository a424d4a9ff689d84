// A body accelerating through still air, computed (i) in the non-inertial frame of the body (fixed
// mesh, the fictitious force -a, inflow shifted by -V(t)) and (ii) in the inertial frame on a mesh
// that translates with the body: the transformation u = u' + V(t) holds step by step when the
// translating mesh advances by the body's velocity at the start of each step (the grid flux of the
// step is then rho V(t^n) . A, the frame velocity the non-inertial fluxes are measured against).
// The two runs differ by V times the divergence the pressure solve leaves (its tolerance) and by
// round-off: the velocities, the pressure and the pressure force on the body agree to that. The
// force is the physical one in both: the frame keeps -rho a as a body force (motion/frame.hpp).
#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "error_norms.hpp"
#include "vehaero/flow/incompressible_flow.hpp"
#include "vehaero/flow/partitioned_domain.hpp"
#include "vehaero/mesh/truck_in_duct.hpp"
#include "vehaero/motion/frame.hpp"
#include "vehaero/motion/moving_mesh.hpp"

using namespace vehaero;

namespace {

// From rest, so that both runs start from a divergence-free field (an impulsive start would not be:
// its first step would differ by V0 div(mdot^0)).
const Vec3 kV0(0.0, 0.0, 0.0);
const Vec3 kAcceleration(200.0, 80.0, 0.0);
constexpr Real kDt = 2e-3;

Vec3 body_velocity(Real t) {
  return kV0 + t * kAcceleration;
}
// Sum of V(t_k) dt over the steps before t = n dt: V0 t + a t (t - dt) / 2.
Vec3 body_position(Real t) {
  return t * kV0 + 0.5 * t * (t - kDt) * kAcceleration;
}

flow::FlowSettings settings(bool in_frame) {
  flow::FlowSettings s;
  s.density = 1.2;
  s.kinematic_viscosity = 1.5e-3;
  s.time_step.mode = flow::TimeStepSettings::Mode::fixed;
  s.time_step.dt = kDt;
  s.pressure.rtol = 1e-13;
  const auto still_air =
      flow::BoundaryCondition::velocity_inlet([](const Vec3&, Real) { return Vec3::Zero(); });
  for (const char* p : {"inlet", "side_windward", "side_leeward"}) s.boundary[p] = still_air;
  s.boundary["outlet"] = flow::BoundaryCondition::outlet();
  s.boundary["top"] = flow::BoundaryCondition::free_slip();
  s.boundary["bottom"] = flow::BoundaryCondition::free_slip();
  s.boundary["vehicle"] = flow::BoundaryCondition::no_slip();  // at rest in the frame / moves with the mesh
  if (in_frame) s.frame = std::make_shared<motion::PrescribedFrame>(body_velocity);
  return s;
}

struct Run {
  flow::PartitionedDomain domain;
  std::unique_ptr<motion::MovingMesh> moving;
  std::unique_ptr<flow::IncompressibleFlow> flow;
  flow::FlowState state;

  Run(const mesh::Mesh& global, bool in_frame, const Communicator& comm) : domain(global, comm) {
    auto& d = domain;
    flow = std::make_unique<flow::IncompressibleFlow>(d.geometry, settings(in_frame), d.layout.get());
    if (!in_frame) {
      moving = std::make_unique<motion::MovingMesh>(d.dm.mesh, d.dm.geometry, d.geometry, d.exchange.get());
      flow->set_mesh_motion(
          *moving, std::make_shared<motion::PrescribedMotion>(
                       d.dm.mesh.points, [](const Vec3& x, Real t) { return Vec3(x + body_position(t)); },
                       [](const Vec3&, Real t) { return body_velocity(t); }));
      state = flow->make_state([](const Vec3&) { return Vec3::Zero(); });
    } else {
      state = flow->make_state([](const Vec3&) { return Vec3(-body_velocity(0)); });
    }
  }
  Vec3 pressure_force() const {
    const fv::Geometry& geometry = domain.geometry;
    const int vehicle = geometry.patch_index("vehicle");
    const auto hb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.boundary_node);
    const auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry.boundary_area);
    const auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.pressure);
    Vec3 f = Vec3::Zero();
    for (Index b = geometry.patch_begin(vehicle); b < geometry.patch_end(vehicle); ++b)
      f -= hp(hb(b)) * Vec3(ha(b, 0), ha(b, 1), ha(b, 2));  // outward from the fluid: onto the body
    return Vec3(domain.dm.comm.sum(f[0]), domain.dm.comm.sum(f[1]), domain.dm.comm.sum(f[2]));
  }
};

}  // namespace

TEST_CASE("non-inertial frame = rigidly translating mesh in the inertial frame", "[motion][frame][mpi]") {
  const Communicator comm = Communicator::world();
  mesh::TruckInDuctOptions options;
  options.elements = mesh::TruckMeshElements::hexa;
  options.spacing.size = 0.3;
  const mesh::Mesh global = mesh::make_truck_in_duct(options).mesh;
  Run frame(global, true, comm), inertial(global, false, comm);

  Real du = 0, dp = 0, df = 0, force_scale = 0;
  for (int k = 0; k < 30; ++k) {
    frame.flow->advance(frame.state);
    inertial.flow->advance(inertial.state);
    const Vec3 V = body_velocity(frame.state.time);
    const auto uf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), frame.state.velocity);
    const auto ui = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), inertial.state.velocity);
    const auto pf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), frame.state.pressure);
    const auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), inertial.state.pressure);
    for (Index n = 0; n < frame.domain.geometry.num_owned; ++n) {
      const Real d = (Vec3(ui(n, 0), ui(n, 1), ui(n, 2)) - V - Vec3(uf(n, 0), uf(n, 1), uf(n, 2))).norm();
      du = !(d <= du) ? d : du;  // NaN-propagating max
      const Real e = std::abs(pi(n) - pf(n));
      dp = !(e <= dp) ? e : dp;
    }
    const Vec3 ff = frame.pressure_force(), fi = inertial.pressure_force();
    df = vehaero::test::max_finite(df, (ff - fi).norm());
    force_scale = vehaero::test::max_finite(force_scale, ff.norm());
  }
  du = comm.max(du);
  dp = comm.max(dp);
  const Real u_scale = body_velocity(30 * kDt).norm();
  const Real p_scale = 1.2 * u_scale * u_scale;
  INFO("velocity " << du / u_scale << ", pressure " << dp / p_scale << ", force " << df / force_scale);
  // The body is really pushed: the pressure force is of order rho a V_body (~ 1e3 N here).
  CHECK(force_scale > 100);
  // Measured: velocity 1e-15, pressure 5e-13, force 4e-15 of their scales (1 and 2 ranks). The
  // velocity and force are at round-off; the pressure carries the solve's tolerance (rtol 1e-13 of
  // a right-hand side ~ 1/dt larger than the pressure). Bounds a factor ~10 above.
  CHECK(du <= 1e-14 * u_scale);
  CHECK(dp <= 5e-12 * p_scale);
  CHECK(df <= 5e-14 * force_scale);
}
