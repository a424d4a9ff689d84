// The C interface (vehaero/capi/vehaero.h): thin wrappers that turn exceptions into status codes and
// a per-thread message, around the coupler's models (TruckVehicleModel, QuasiSteadyAeroModel,
// LesAerodynamicModel).
#include "vehaero/capi/vehaero.h"

#include <exception>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <utility>

#include <petscsys.h>
#include <Kokkos_Core.hpp>

#include "vehaero/aero/coefficient_table.hpp"
#include "vehaero/core/error.hpp"
#include "vehaero/core/parallel.hpp"
#include "vehaero/coupler/crosswind_case.hpp"
#include "vehaero/coupler/quasi_steady_case.hpp"
#include "vehaero/coupler/quasi_steady_model.hpp"
#include "vehaero/coupler/truck_vehicle_model.hpp"
#include "vehaero/vehicle/truck_parameters.hpp"

struct vehaero_vehicle {
  vehaero::coupler::TruckVehicleModel model;
};

struct vehaero_aero_model {
  std::unique_ptr<vehaero::coupler::AerodynamicModel> model;
  bool initialized = false;
};

namespace {

using namespace vehaero;

thread_local std::string g_last_error;
std::optional<Environment> g_environment;  // set up by vehaero_initialize()
bool g_borrowed = false;                   // set up by the host program (a C++ vehaero::Environment)
bool g_finalized = false;                  // torn down: MPI cannot be initialised again

/// A failure of the caller's arguments (null pointers, call order): VEHAERO_ERROR_ARGUMENT.
struct ArgumentError : std::exception {
  explicit ArgumentError(std::string m) : message(std::move(m)) {}
  const char* what() const noexcept override { return message.c_str(); }
  std::string message;
};

void need(bool condition, const char* function, const char* what) {
  if (!condition) throw ArgumentError(std::string(function) + ": " + what);
}

void need_environment(const char* function) {
  need(g_environment.has_value() || g_borrowed, function,
       "vehaero_initialize() has not been called (or vehaero_finalize() has)");
}

/// Runs `body`, turning every exception into a status and the message of vehaero_last_error().
template <class Body>
vehaero_status guarded(Body&& body) noexcept {
  try {
    body();
    return VEHAERO_OK;
  } catch (const ArgumentError& e) {
    g_last_error = e.what();
    return VEHAERO_ERROR_ARGUMENT;
  } catch (const Error& e) {
    g_last_error = e.what();
    return VEHAERO_ERROR_INPUT;
  } catch (const std::bad_alloc&) {
    g_last_error = "out of memory";
    return VEHAERO_ERROR_MEMORY;
  } catch (const std::exception& e) {
    g_last_error = e.what();
    return VEHAERO_ERROR_INTERNAL;
  } catch (...) {
    g_last_error = "unknown error";
    return VEHAERO_ERROR_INTERNAL;
  }
}

VehicleMotion to_cpp(const vehaero_motion& m) {
  VehicleMotion v;
  v.time = m.time;
  v.X = m.X;
  v.Y = m.Y;
  v.yaw = m.yaw;
  v.U = m.U;
  v.V = m.V;
  v.yaw_rate = m.yaw_rate;
  v.ax_earth = m.ax_earth;
  v.ay_earth = m.ay_earth;
  v.yaw_acceleration = m.yaw_acceleration;
  return v;
}

vehaero_motion to_c(const VehicleMotion& v) {
  return {v.time, v.X, v.Y, v.yaw, v.U, v.V, v.yaw_rate, v.ax_earth, v.ay_earth, v.yaw_acceleration};
}

AeroLoads to_cpp(const vehaero_loads& l) {
  AeroLoads a;
  a.force = Vec3(l.force[0], l.force[1], l.force[2]);
  a.moment = Vec3(l.moment[0], l.moment[1], l.moment[2]);
  return a;
}

vehaero_loads to_c(const AeroLoads& a) {
  return {{a.force.x(), a.force.y(), a.force.z()}, {a.moment.x(), a.moment.y(), a.moment.z()}};
}

}  // namespace

extern "C" {

const char* vehaero_last_error(void) {
  return g_last_error.c_str();
}

const char* vehaero_version(void) {
  return VEHAERO_VERSION_STRING;
}

vehaero_status vehaero_initialize(int* argc, char*** argv) {
  return guarded([&] {
    need(!g_environment && !g_borrowed && !g_finalized, "vehaero_initialize",
         "called more than once in this process");
    PetscBool petsc_up = PETSC_FALSE;
    PetscInitialized(&petsc_up);
    if (petsc_up && Kokkos::is_initialized()) {  // a C++ host's Environment: use it, leave it to the host
      g_borrowed = true;
      return;
    }
    int no_argc = 0;
    char* no_args[] = {nullptr};
    char** no_argv = no_args;
    g_environment.emplace(argc ? *argc : no_argc, argv ? *argv : no_argv);
  });
}

vehaero_status vehaero_finalize(void) {
  return guarded([&] {
    need_environment("vehaero_finalize");
    if (g_borrowed) {
      g_borrowed = false;
      return;
    }
    g_environment.reset();
    g_finalized = true;
  });
}

vehaero_status vehaero_rank(int* rank, int* size) {
  return guarded([&] {
    need(rank && size, "vehaero_rank", "rank or size is NULL");
    need_environment("vehaero_rank");
    const Communicator world = Communicator::world();
    *rank = world.rank();
    *size = world.size();
  });
}

vehaero_status vehaero_vehicle_create(const char* parameter_file, double initial_X,
                                      vehaero_vehicle** vehicle) {
  return guarded([&] {
    need(vehicle != nullptr, "vehaero_vehicle_create", "vehicle is NULL");
    *vehicle = nullptr;
    need(parameter_file != nullptr, "vehaero_vehicle_create", "parameter_file is NULL");
    need_environment("vehaero_vehicle_create");
    vehicle::TruckParameters p = vehicle::TruckParameters::from_file(parameter_file);
    p.validate();
    vehicle::TruckModel truck(p, *vehicle::make_tyre_model(p.tyres));
    vehicle::TruckState start = truck.straight_running();
    start.X = initial_X;
    truck.reset(start);
    *vehicle = new vehaero_vehicle{coupler::TruckVehicleModel(std::move(truck))};
  });
}

vehaero_status vehaero_vehicle_trim(vehaero_vehicle* vehicle, const vehaero_loads* loads) {
  return guarded([&] {
    need(vehicle && loads, "vehaero_vehicle_trim", "vehicle or loads is NULL");
    vehicle::TruckModel& truck = vehicle->model.truck();
    vehicle::TruckState start = truck.straight_running();
    start.X = truck.state().X;
    start.time = truck.state().time;
    truck.reset(start, to_cpp(*loads));
    truck.trim_speed_control(to_cpp(*loads));
  });
}

vehaero_status vehaero_vehicle_advance(vehaero_vehicle* vehicle, double dt, const vehaero_loads* loads) {
  return guarded([&] {
    need(vehicle && loads, "vehaero_vehicle_advance", "vehicle or loads is NULL");
    need(dt > 0, "vehaero_vehicle_advance", "the time step must be positive");
    vehicle->model.advance(dt, to_cpp(*loads));
  });
}

vehaero_status vehaero_vehicle_motion(const vehaero_vehicle* vehicle, vehaero_motion* motion) {
  return guarded([&] {
    need(vehicle && motion, "vehaero_vehicle_motion", "vehicle or motion is NULL");
    *motion = to_c(vehicle->model.motion());
  });
}

vehaero_status vehaero_vehicle_steering(const vehaero_vehicle* vehicle, double* steering_wheel,
                                        double* road_wheel) {
  return guarded([&] {
    need(vehicle && steering_wheel && road_wheel, "vehaero_vehicle_steering",
         "vehicle, steering_wheel or road_wheel is NULL");
    *steering_wheel = vehicle->model.truck().state().A;
    *road_wheel = vehicle->model.truck().report().delta;
  });
}

vehaero_status vehaero_vehicle_destroy(vehaero_vehicle* vehicle) {
  return guarded([&] { delete vehicle; });
}

vehaero_status vehaero_aero_create_quasi_steady(const char* case_file, vehaero_aero_model** model) {
  return guarded([&] {
    need(model != nullptr, "vehaero_aero_create_quasi_steady", "model is NULL");
    *model = nullptr;
    need(case_file != nullptr, "vehaero_aero_create_quasi_steady", "case_file is NULL");
    need_environment("vehaero_aero_create_quasi_steady");
    const coupler::QuasiSteadyCase c = coupler::read_quasi_steady_case(case_file);
    const auto table = aero::AeroCoefficientTable::from_file(c.coefficient_file, c.degrees);
    auto m =
        std::make_unique<coupler::QuasiSteadyAeroModel>(aero::QuasiSteadyAerodynamics(table, c.wind, c.aero));
    *model = new vehaero_aero_model{std::move(m), false};
  });
}

vehaero_status vehaero_aero_create_les(const char* case_file, vehaero_aero_model** model) {
  return guarded([&] {
    need(model != nullptr, "vehaero_aero_create_les", "model is NULL");
    *model = nullptr;
    need(case_file != nullptr, "vehaero_aero_create_les", "case_file is NULL");
    need_environment("vehaero_aero_create_les");
    const coupler::CrosswindCase c = coupler::read_crosswind_case(case_file);
    coupler::CrosswindAeroModel les = coupler::make_crosswind_aero_model(c, Communicator::world());
    *model = new vehaero_aero_model{std::move(les.model), false};
  });
}

vehaero_status vehaero_aero_initialize(vehaero_aero_model* model, const vehaero_motion* motion) {
  return guarded([&] {
    need(model && motion, "vehaero_aero_initialize", "model or motion is NULL");
    model->model->initialize(to_cpp(*motion));
    model->initialized = true;
  });
}

vehaero_status vehaero_aero_advance(vehaero_aero_model* model, const vehaero_motion* motion_at_new_time,
                                    double dt) {
  return guarded([&] {
    need(model && motion_at_new_time, "vehaero_aero_advance", "model or motion_at_new_time is NULL");
    need(model->initialized, "vehaero_aero_advance", "vehaero_aero_initialize() has not been called");
    need(dt > 0, "vehaero_aero_advance", "the time step must be positive");
    model->model->advance(to_cpp(*motion_at_new_time), dt);
  });
}

vehaero_status vehaero_aero_loads(const vehaero_aero_model* model, vehaero_loads* loads) {
  return guarded([&] {
    need(model && loads, "vehaero_aero_loads", "model or loads is NULL");
    need(model->initialized, "vehaero_aero_loads", "vehaero_aero_initialize() has not been called");
    *loads = to_c(model->model->loads());
  });
}

vehaero_status vehaero_aero_max_time_step(const vehaero_aero_model* model, double* dt) {
  return guarded([&] {
    need(model && dt, "vehaero_aero_max_time_step", "model or dt is NULL");
    *dt = model->model->max_time_step();
  });
}

vehaero_status vehaero_aero_destroy(vehaero_aero_model* model) {
  return guarded([&] { delete model; });
}

}  // extern "C"
