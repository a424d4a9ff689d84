// A user program built against the installed libvehaero: reads the installed quasi-steady crosswind
// case (vehicle file, .tir tyre, coefficient table) and couples the truck with the quasi-steady
// aerodynamics for 0.5 s, so that the core, tyre, vehicle, aero and coupler libraries are loaded
// and used.
//   consumer CASE.toml
#include <vehaero/aero/coefficient_table.hpp>
#include <vehaero/core/parallel.hpp>
#include <vehaero/coupler/coupled_run.hpp>
#include <vehaero/coupler/quasi_steady_case.hpp>
#include <vehaero/coupler/quasi_steady_model.hpp>
#include <vehaero/coupler/truck_vehicle_model.hpp>

#include <cmath>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  vehaero::Environment env(argc, argv);
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer CASE.toml\n");
    return 2;
  }
  try {
    using namespace vehaero;
    const coupler::QuasiSteadyCase c = coupler::read_quasi_steady_case(argv[1]);
    const auto table = aero::AeroCoefficientTable::from_file(c.coefficient_file, c.degrees);
    coupler::QuasiSteadyAeroModel aero_model(aero::QuasiSteadyAerodynamics(table, c.wind, c.aero));
    vehicle::TruckModel truck(c.truck, *vehicle::make_tyre_model(c.truck.tyres));
    vehicle::TruckState start = truck.straight_running();
    start.X = c.initial_X;
    truck.reset(start);
    coupler::TruckVehicleModel vehicle_model(std::move(truck));
    const double duration = 0.5;
    coupler::CoupledRun run(aero_model, vehicle_model, {c.time_step, start.time + duration});
    run.run();
    const VehicleMotion m = vehicle_model.motion();
    std::printf("consumer: %ld steps, X = %.6f m, U = %.6f m/s, Fx = %.3f N\n", run.steps(), m.X, m.U,
                aero_model.loads().force.x());
    // Outside the wind the truck drives straight at about its initial speed: X advances by
    // U * duration less the drag's deceleration (about 0.05 m of 12.5 m); 1 % of U bounds that.
    const bool ok = std::isfinite(m.X) && std::abs(m.X - (start.X + start.U * duration)) < 0.01 * start.U;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: error: %s\n", e.what());
    return 1;
  }
}
