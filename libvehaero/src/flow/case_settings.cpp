#include "vehaero/flow/case_settings.hpp"

#include <algorithm>
#include <set>

namespace vehaero::flow {
namespace {

// [flow.convection] (fv/reconstruction.hpp). The region is read for either scheme (switching the
// scheme keeps the file valid) and used by upwind3_limited only, which requires one.
void read_convection(const CaseTable& c, const CaseTable& flow, FlowSettings& s) {
  const std::string scheme = c.get_choice("scheme", {"central_upwind", "upwind3_limited"}, "central_upwind");
  s.convection.scheme = scheme == "upwind3_limited" ? fv::ConvectionScheme::upwind3_limited
                                                    : fv::ConvectionScheme::central_upwind;
  if (c.has("upwind_fraction")) {
    if (flow.has("upwind_fraction"))
      c.fail("upwind_fraction", "the upwind fraction is also given in [" + flow.path() + "]; give it once");
    s.upwind_fraction = c.get_real("upwind_fraction", Range::closed(0, 1));
  }
  s.convection.limiter_K = c.get_real("limiter_K", s.convection.limiter_K, Range::positive());
  const std::string usage = "region = \"everywhere\" or region = { min = [x, y, z], max = [x, y, z] }";
  if (!c.has("region")) {
    if (scheme == "upwind3_limited")
      c.fail("region", "scheme = \"upwind3_limited\" needs a region: " + usage);
    return;
  }
  std::string word;
  bool is_string = true;
  try {
    word = c.get_string("region");
  } catch (const Error&) {
    is_string = false;
  }
  if (is_string) {
    if (word != "everywhere") c.fail("region", "'" + word + "' is not a region: " + usage);
    s.convection.region = fv::AxisBox::everywhere();
    return;
  }
  const CaseTable r = c.table("region");
  fv::AxisBox box;
  box.min = r.get_vec3("min");
  box.max = r.get_vec3("max");
  for (int d = 0; d < 3; ++d)
    if (box.min[d] > box.max[d])
      r.fail("max", fmt::format("max[{}] = {} is below min[{}] = {}", d, box.max[d], d, box.min[d]));
  s.convection.region = box;
}

}  // namespace

FlowSettings read_flow_settings(const CaseTable& t, const std::vector<std::string>& patch_names) {
  FlowSettings s;
  s.density = t.get_real("density", s.density, Range::positive());
  s.kinematic_viscosity = t.get_real("kinematic_viscosity", s.kinematic_viscosity, Range::non_negative());
  s.upwind_fraction = t.get_real("upwind_fraction", s.upwind_fraction, Range::closed(0, 1));
  s.nonorthogonal_correctors = static_cast<int>(
      t.get_int("nonorthogonal_correctors", s.nonorthogonal_correctors, Range::closed(0, 100)));
  s.skew_flux_memory = t.get_real("skew_flux_memory", s.skew_flux_memory, Range::closed(0, 1));
  if (const auto c = t.optional_table("convection")) read_convection(*c, t, s);

  if (const auto ts = t.optional_table("time_step")) {
    const std::string mode = ts->get_choice("mode", {"courant", "fixed"}, "courant");
    if (mode == "fixed") {
      s.time_step.mode = TimeStepSettings::Mode::fixed;
      s.time_step.dt = ts->get_real("dt", Range::positive());
    } else {
      s.time_step.mode = TimeStepSettings::Mode::courant;
      s.time_step.target_courant = ts->get_real("courant", s.time_step.target_courant, Range::positive());
      s.time_step.max_diffusion_number =
          ts->get_real("max_diffusion_number", s.time_step.max_diffusion_number, Range::closed(1e-6, 0.5));
      s.time_step.max_dt = ts->get_real("max_dt", s.time_step.max_dt, Range::positive());
    }
  }

  if (const auto p = t.optional_table("pressure")) {
    const std::string mode = p->get_choice("mode", {"tolerance", "fixed_iterations"}, "tolerance");
    if (mode == "fixed_iterations") {
      s.pressure.mode = PressureSolverSettings::Mode::fixed_iterations;
      s.pressure.iterations =
          static_cast<int>(p->get_int("iterations", s.pressure.iterations, Range::at_least(1)));
    } else {
      s.pressure.mode = PressureSolverSettings::Mode::relative_tolerance;
      s.pressure.rtol = p->get_real("rtol", s.pressure.rtol, Range{0, 1, true, true});
      s.pressure.max_iterations =
          static_cast<int>(p->get_int("max_iterations", s.pressure.max_iterations, Range::at_least(1)));
    }
    {
      using P = PressureSolverSettings::Preconditioner;
      const std::string pc =
          p->get_choice("preconditioner", {"automatic", "icc", "gamg", "boomeramg"}, "automatic");
      s.pressure.preconditioner = pc == "icc"         ? P::icc
                                  : pc == "gamg"      ? P::gamg
                                  : pc == "boomeramg" ? P::boomeramg
                                                      : P::automatic;
    }
    s.pressure.options_prefix = p->get_string("prefix", s.pressure.options_prefix);
    s.pressure.petsc_options = p->get_string("options", s.pressure.petsc_options);
    s.neumann = p->get_choice("neumann", {"null_space", "reference_node"}, "null_space") == "reference_node"
                    ? NeumannHandling::reference_node
                    : NeumannHandling::null_space;
  }

  for (const auto& b : t.tables("boundary")) {
    const std::string patch = b.get_string("patch");
    if (std::find(patch_names.begin(), patch_names.end(), patch) == patch_names.end()) {
      std::string known;
      for (const auto& n : patch_names) known += (known.empty() ? "" : ", ") + n;
      b.fail("patch", "the mesh has no patch '" + patch + "' (patches: " + known + ")");
    }
    if (s.boundary.count(patch)) b.fail("patch", "patch '" + patch + "' has a second boundary condition");
    const std::string type =
        b.get_choice("type", {"velocity_inlet", "no_slip", "moving_wall", "free_slip", "outlet"});
    BoundaryCondition bc;
    if (type == "velocity_inlet") {
      const Vec3 u = b.get_vec3("velocity");
      bc = BoundaryCondition::velocity_inlet([u](const Vec3&, Real) { return u; });
    } else if (type == "no_slip") {
      bc = BoundaryCondition::no_slip();
    } else if (type == "moving_wall") {
      bc = BoundaryCondition::moving_wall(b.get_vec3("velocity"));
    } else if (type == "free_slip") {
      bc = BoundaryCondition::free_slip();
    } else {
      bc = BoundaryCondition::outlet(b.get_real("pressure", 0.0));
    }
    if (type == "no_slip" || type == "moving_wall") {
      if (b.get_choice("wall_model", {"none", "spalding"}, "none") == "spalding")
        bc.wall_model = BoundaryCondition::WallModel::spalding;
    } else if (b.has("wall_model")) {
      b.fail("wall_model", "only no_slip and moving_wall patches take a wall model, not " + type);
    }
    s.boundary.emplace(patch, std::move(bc));
  }
  for (const auto& name : patch_names)
    if (!s.boundary.count(name))
      t.fail("boundary", "no [[" + t.path() + ".boundary]] entry for patch '" + name + "'");
  if (t.has("les_wall_patches")) {
    s.les.wall_patches = t.get_strings("les_wall_patches");
    for (const auto& name : s.les.wall_patches) {
      const auto it = s.boundary.find(name);
      if (it == s.boundary.end()) t.fail("les_wall_patches", "the mesh has no patch '" + name + "'");
      if (it->second.kind != BoundaryCondition::Kind::wall)
        t.fail("les_wall_patches", "patch '" + name + "' is not a wall (no_slip or moving_wall)");
    }
  }
  return s;
}

void read_les_settings(const CaseTable& root, FlowSettings& settings) {
  if (const auto les = root.optional_table("les")) settings.les.model = les::make_subgrid_model(*les);
  if (const auto law = root.optional_table("wall_model"))
    settings.les.wall_law = les::SpaldingLaw::from_case(*law);
}

std::vector<mesh::PeriodicPair> read_periodic_pairs(const CaseTable& t,
                                                    const std::vector<std::string>& patch_names) {
  std::vector<mesh::PeriodicPair> pairs;
  std::set<std::string> used;
  for (const auto& entry : t.tables("periodic")) {
    const auto names = entry.get_strings("patches");
    if (names.size() != 2)
      entry.fail("patches", fmt::format("a periodic pair names two patches [a, b], not {}", names.size()));
    if (names[0] == names[1]) entry.fail("patches", "patch '" + names[0] + "' is paired with itself");
    for (const auto& name : names) {
      if (std::find(patch_names.begin(), patch_names.end(), name) == patch_names.end()) {
        std::string known;
        for (const auto& n : patch_names) known += (known.empty() ? "" : ", ") + n;
        entry.fail("patches", "the mesh has no patch '" + name + "' (patches: " + known + ")");
      }
      if (!used.insert(name).second) entry.fail("patches", "patch '" + name + "' is in two periodic pairs");
    }
    const Vec3 translation = entry.get_vec3("translation");
    if (!(translation.norm() > 0))
      entry.fail("translation", "the translation of a periodic pair must not be zero");
    pairs.push_back({names[0], names[1], translation});
  }
  return pairs;
}

}  // namespace vehaero::flow
