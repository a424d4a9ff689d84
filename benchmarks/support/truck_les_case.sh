# Sourced by the benchmark scripts: the truck-in-duct LES case of vehaero-flow that they time.
#   write_truck_les_case CASE_FILE MESH_FILE END_TIME [PRESSURE_LINES]
# 25.1 m/s head wind from the inlet, outlet at p = 0, slip on the duct's sides, top and bottom, no slip
# on the truck, Smagorinsky C_s = 0.15 (Van Driest damping), air; the pressure to a 1e-6 relative
# residual. Everything else (time step, preconditioner) is vehaero-flow's default, unless
# PRESSURE_LINES adds keys to [flow.pressure] (e.g. 'preconditioner = "icc"').
write_truck_les_case() {
  local case_file=$1 mesh=$2 end_time=$3 pressure_lines=${4:-}
  cat > "$case_file" <<CASE
[mesh]
file = "$mesh"

[flow]
density = 1.2
kinematic_viscosity = 1.5e-5

[flow.pressure]
rtol = 1e-6
$pressure_lines

[[flow.boundary]]
patch = "inlet"
type = "velocity_inlet"
velocity = [-25.1, 0.0, 0.0]
[[flow.boundary]]
patch = "outlet"
type = "outlet"
[[flow.boundary]]
patch = "side_windward"
type = "free_slip"
[[flow.boundary]]
patch = "side_leeward"
type = "free_slip"
[[flow.boundary]]
patch = "top"
type = "free_slip"
[[flow.boundary]]
patch = "bottom"
type = "free_slip"
[[flow.boundary]]
patch = "vehicle"
type = "no_slip"

[les]
model = "smagorinsky"
coefficient = 0.15

[run]
end_time = $end_time
initial_velocity = [-25.1, 0.0, 0.0]
progress_interval = 10

[output]
history = "history.csv"
history_interval = 1
CASE
}
