/* The C interface of libvehaero, for C, Fortran (bind(C)) and Python (ctypes, cffi) codes: a vehicle
 * model and an aerodynamic model behind opaque handles, exchanging the vehicle's motion and the
 * aerodynamic loads once per step as the C++ coupler does (vehaero/coupler/models.hpp):
 *
 *     vehaero_initialize(&argc, &argv);
 *     vehaero_vehicle_create("truck_9t.toml", 0.0, &vehicle);
 *     vehaero_aero_create_quasi_steady("quasi_steady.toml", &aero);
 *     vehaero_vehicle_motion(vehicle, &motion);
 *     vehaero_aero_initialize(aero, &motion);
 *     loop: vehaero_aero_loads(aero, &loads);              loads at t_n
 *           vehaero_vehicle_advance(vehicle, dt, &loads);  the vehicle over [t_n, t_n+1]
 *           vehaero_vehicle_motion(vehicle, &motion);      its motion at t_n+1
 *           vehaero_aero_advance(aero, &motion, dt);       the flow to t_n+1
 *     vehaero_aero_destroy(aero); vehaero_vehicle_destroy(vehicle); vehaero_finalize();
 *
 * Every function returns a vehaero_status; on anything but VEHAERO_OK, vehaero_last_error() gives
 * the message (naming the file, line and key for bad input). No C++ exception crosses this
 * interface. Units are SI, angles in radians; frames as in the C++ library: earth X along the road,
 * Y left, Z up; body axes x forward, y left, z up; yaw counter-clockwise seen from above; loads
 * about the centre of gravity in body axes. Handles are not thread-safe; the message is kept per
 * thread. */
#ifndef VEHAERO_CAPI_VEHAERO_H
#define VEHAERO_CAPI_VEHAERO_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vehaero_status {
  VEHAERO_OK = 0,
  VEHAERO_ERROR_INPUT = 1,    /* a file, key or value that cannot be used (the message names it) */
  VEHAERO_ERROR_ARGUMENT = 2, /* a null handle or pointer, a non-positive time step, a wrong call order */
  VEHAERO_ERROR_MEMORY = 3,   /* out of memory */
  VEHAERO_ERROR_INTERNAL = 4  /* any other failure inside the library */
} vehaero_status;

/* Planar rigid-body motion of the vehicle's centre of gravity (CG). */
typedef struct vehaero_motion {
  double time;               /* s */
  double X, Y;               /* CG position, earth frame (m) */
  double yaw;                /* psi (rad) */
  double U, V;               /* CG velocity, body axes (m/s) */
  double yaw_rate;           /* d psi / dt (rad/s) */
  double ax_earth, ay_earth; /* CG acceleration, earth frame (m/s^2) */
  double yaw_acceleration;   /* d^2 psi / dt^2 (rad/s^2) */
} vehaero_motion;

/* Aerodynamic loads about the CG in body axes: (Fx, Fy, Fz) in N, (Mx, My, Mz) in N m. */
typedef struct vehaero_loads {
  double force[3];
  double moment[3];
} vehaero_loads;

typedef struct vehaero_vehicle vehaero_vehicle;       /* opaque */
typedef struct vehaero_aero_model vehaero_aero_model; /* opaque */

/* The message of the last call on this thread that did not return VEHAERO_OK ("" if none). The
 * pointer stays valid until the next failing call on this thread. */
const char* vehaero_last_error(void);
/* The library's version, "major.minor.patch". */
const char* vehaero_version(void);

/* Sets up MPI (through PETSc) and Kokkos, once per process, before any other call but the two above;
 * argc and argv may be NULL. vehaero_finalize() tears them down (destroy the models first); no call
 * may follow it. In a program that already holds a C++ vehaero::Environment, both leave MPI, PETSc
 * and Kokkos to it. */
vehaero_status vehaero_initialize(int* argc, char*** argv);
vehaero_status vehaero_finalize(void);
/* This process's rank in MPI_COMM_WORLD and the number of ranks (for output on one rank only). */
vehaero_status vehaero_rank(int* rank, int* size);

/* The three-axle truck with its steering system, driver and tyres, from a vehicle parameter file
 * (examples/vehicles/truck_9t.toml); it starts in straight running at the file's speed with its CG
 * at X = initial_X, Y = 0, t = 0, with no aerodynamic load. */
vehaero_status vehaero_vehicle_create(const char* parameter_file, double initial_X,
                                      vehaero_vehicle** vehicle);
/* Restarts it in steady straight running under `loads` (at its current X and time), the speed
 * control trimmed to hold its speed against them. */
vehaero_status vehaero_vehicle_trim(vehaero_vehicle* vehicle, const vehaero_loads* loads);
/* One RK4 step of dt > 0 with the loads held constant over it. */
vehaero_status vehaero_vehicle_advance(vehaero_vehicle* vehicle, double dt, const vehaero_loads* loads);
vehaero_status vehaero_vehicle_motion(const vehaero_vehicle* vehicle, vehaero_motion* motion);
/* Steering-wheel angle A and road-wheel angle delta (rad) of the last step. */
vehaero_status vehaero_vehicle_steering(const vehaero_vehicle* vehicle, double* steering_wheel,
                                        double* road_wheel);
vehaero_status vehaero_vehicle_destroy(vehaero_vehicle* vehicle); /* NULL is accepted */

/* The quasi-steady aerodynamics of a quasi-steady case file (examples/crosswind_truck/
 * quasi_steady.toml: coefficient table, reference geometry, air, crosswind region). */
vehaero_status vehaero_aero_create_quasi_steady(const char* case_file, vehaero_aero_model** model);
/* The LES of a coupled crosswind case file (examples/crosswind_truck/coupled.toml: the truck-in-duct
 * mesh, the flow settings, the traversing gust, the yaw key frames). Collective over MPI_COMM_WORLD:
 * every rank calls it, and every later call on the model, with the same arguments. */
vehaero_status vehaero_aero_create_les(const char* case_file, vehaero_aero_model** model);
/* Starts the model with the motion at the start time (the LES: air at rest in the earth frame). */
vehaero_status vehaero_aero_initialize(vehaero_aero_model* model, const vehaero_motion* motion);
/* Advances the model from t_n to motion_at_new_time->time = t_n + dt. */
vehaero_status vehaero_aero_advance(vehaero_aero_model* model, const vehaero_motion* motion_at_new_time,
                                    double dt);
/* The loads at the time of the last motion received. */
vehaero_status vehaero_aero_loads(const vehaero_aero_model* model, vehaero_loads* loads);
/* The largest step the model can take next (the LES's Courant limit; HUGE_VAL if none). */
vehaero_status vehaero_aero_max_time_step(const vehaero_aero_model* model, double* dt);
vehaero_status vehaero_aero_destroy(vehaero_aero_model* model); /* NULL is accepted */

#ifdef __cplusplus
}
#endif

#endif /* VEHAERO_CAPI_VEHAERO_H */
