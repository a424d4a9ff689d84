/* Couples the truck (vehicle side) with an aerodynamic model through libvehaero's C API, with the
 * explicit exchange of the seed paper (Section 2.2.3): loads at t_n drive the vehicle over
 * [t_n, t_n+1], then the aerodynamic model moves to t_n+1 with the new motion.
 *
 *   couple VEHICLE.toml quasi-steady CASE.toml DURATION [DT]            quasi-steady aerodynamics
 *   couple VEHICLE.toml les CASE.toml DURATION [DT [PRECURSOR]]         the LES of a crosswind case
 *
 * PRECURSOR (s, default 0): the aerodynamic model first runs that long with the truck held straight
 * at its speed, ending at t = 0 (the LES starts from air at rest, so that its start-up transient is
 * over before the truck feels the loads), then the coupling starts.
 *
 * Prints (on rank 0) the motion and the loads every 0.5 s and the peak lateral deviation; exit
 * status 0 on success, 1 with the library's message on an error. Under mpiexec every rank runs the
 * same program: the LES is distributed over them, the vehicle and the quasi-steady model are not. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vehaero/capi/vehaero.h>

static int check(vehaero_status status, const char* call) {
  if (status != VEHAERO_OK)
    fprintf(stderr, "couple: %s failed (%d): %s\n", call, (int)status, vehaero_last_error());
  return status == VEHAERO_OK;
}

static int g_rank = 0; /* every rank runs the same coupling; rank 0 prints */

static void print_state(const vehaero_motion* m, const vehaero_loads* l) {
  if (g_rank != 0) return;
  printf("t = %6.3f s  X = %8.3f m  Y = %8.4f m  yaw = %8.5f rad  Fy = %9.1f N  Mz = %10.1f N m\n", m->time,
         m->X, m->Y, m->yaw, l->force[1], l->moment[2]);
}

int main(int argc, char** argv) {
  if (argc < 5 || (strcmp(argv[2], "quasi-steady") != 0 && strcmp(argv[2], "les") != 0)) {
    fprintf(stderr, "usage: couple VEHICLE.toml quasi-steady|les CASE.toml DURATION [DT [PRECURSOR]]\n");
    return 2;
  }
  const double duration = atof(argv[4]);
  const double requested_dt = argc > 5 ? atof(argv[5]) : 1e-3;
  const double precursor = argc > 6 ? atof(argv[6]) : 0.0;
  int ok = check(vehaero_initialize(&argc, &argv), "vehaero_initialize");
  int size = 1;
  ok = ok && check(vehaero_rank(&g_rank, &size), "vehaero_rank");
  vehaero_vehicle* vehicle = NULL;
  vehaero_aero_model* aero = NULL;
  vehaero_motion motion;
  vehaero_loads loads;
  double peak_Y = 0, next_print = 0;

  ok = ok && check(vehaero_vehicle_create(argv[1], 0.0, &vehicle), "vehaero_vehicle_create");
  if (strcmp(argv[2], "les") == 0)
    ok = ok && check(vehaero_aero_create_les(argv[3], &aero), "vehaero_aero_create_les");
  else
    ok = ok && check(vehaero_aero_create_quasi_steady(argv[3], &aero), "vehaero_aero_create_quasi_steady");
  ok = ok && check(vehaero_vehicle_motion(vehicle, &motion), "vehaero_vehicle_motion");
  if (ok && precursor > 0) {
    /* The truck held straight at its speed from t = -PRECURSOR to 0: a motion given to the model. */
    vehaero_motion held = motion;
    held.time = -precursor;
    held.X = motion.X - motion.U * precursor;
    ok = check(vehaero_aero_initialize(aero, &held), "vehaero_aero_initialize");
    while (ok && held.time < 0) {
      double dt = requested_dt, aero_dt = 0;
      ok = check(vehaero_aero_max_time_step(aero, &aero_dt), "vehaero_aero_max_time_step");
      if (aero_dt < dt) dt = aero_dt;
      if (-held.time < dt) dt = -held.time; /* ends exactly at t = 0 */
      held.time += dt;
      held.X += held.U * dt;
      ok = ok && check(vehaero_aero_advance(aero, &held, dt), "vehaero_aero_advance");
    }
    if (ok && g_rank == 0) printf("precursor of %g s done\n", precursor);
  }
  /* Start in steady straight running under the loads at t = 0 (as vehaero-quasi-steady does); a
   * model that already holds its state at t = 0 (after the precursor) keeps it. */
  ok = ok && check(vehaero_aero_initialize(aero, &motion), "vehaero_aero_initialize");
  ok = ok && check(vehaero_aero_loads(aero, &loads), "vehaero_aero_loads");
  ok = ok && check(vehaero_vehicle_trim(vehicle, &loads), "vehaero_vehicle_trim");
  ok = ok && check(vehaero_vehicle_motion(vehicle, &motion), "vehaero_vehicle_motion");
  ok = ok && check(vehaero_aero_initialize(aero, &motion), "vehaero_aero_initialize");
  const double end_time = motion.time + duration;

  while (ok && motion.time < end_time - 1e-9 * requested_dt) {
    double dt = requested_dt, aero_dt = 0;
    ok = check(vehaero_aero_max_time_step(aero, &aero_dt), "vehaero_aero_max_time_step");
    if (aero_dt < dt) dt = aero_dt;
    if (end_time - motion.time < dt) dt = end_time - motion.time;
    ok = ok && check(vehaero_aero_loads(aero, &loads), "vehaero_aero_loads"); /* loads at t_n */
    if (ok && motion.time >= next_print - 1e-9) {
      print_state(&motion, &loads);
      next_print += 0.5;
    }
    ok = ok && check(vehaero_vehicle_advance(vehicle, dt, &loads), "vehaero_vehicle_advance");
    ok = ok && check(vehaero_vehicle_motion(vehicle, &motion), "vehaero_vehicle_motion"); /* t_n+1 */
    ok = ok && check(vehaero_aero_advance(aero, &motion, dt), "vehaero_aero_advance");
    if (ok && fabs(motion.Y) > fabs(peak_Y)) peak_Y = motion.Y;
  }
  if (ok) {
    ok = check(vehaero_aero_loads(aero, &loads), "vehaero_aero_loads");
    print_state(&motion, &loads);
    if (g_rank == 0) printf("peak lateral deviation Y = %.6f m; final yaw = %.8f rad\n", peak_Y, motion.yaw);
  }
  /* The models go before vehaero_finalize(), which tears down MPI, PETSc and Kokkos. */
  vehaero_aero_destroy(aero);
  vehaero_vehicle_destroy(vehicle);
  if (!check(vehaero_finalize(), "vehaero_finalize")) ok = 0;
  return ok ? 0 : 1;
}
