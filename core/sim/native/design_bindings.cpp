// pybind11 bindings of the design evaluation (design_eval.hpp). The model's parts are typed
// classes (PackItem, ThrusterSpec, MeshTemplate, Rings, PressureHull, Smoothing, HullWrench, FinSizing,
// Mission, Propulsion, Objective, DesignModel), each checked once when it is built: a bad field
// raises ValueError("<Class>.<field>: <allowed range>"). core/design/native.py builds them once
// per topology; `DesignEvaluator(model)` then evaluates `evaluate(x, jacobian)`, one call per
// point; a bad x raises ValueError("theta[<k>]: ...") (the Python side names the entry).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "design_eval.hpp"
#include "slsqp_driver.hpp"

namespace py = pybind11;

namespace {

using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;
using I64 = py::array_t<int64_t, py::array::c_style>;  // integer arrays only (no float → int cast)

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void bad(const std::string& field, const std::string& msg) { throw py::value_error(field + ": " + msg); }

std::string num(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// An interval of allowed values, open or closed at each end.
struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  std::string text() const {
    return (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  }
  bool holds(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);  // NaN fails both
  }
};
const Range kFinite{-kInf, kInf, true, true};
const Range kPositive{0, kInf, true, true};
const Range kNonNegative{0, kInf, false, true};
const Range kUnitOpenLow{0, 1, true, false};  // (0, 1]
const Range kUnitOpenHigh{0, 1, false, true};  // [0, 1)
const Range kUnitClosed{0, 1, false, false};

double real(const std::string& field, double v, const Range& r) {
  if (!r.holds(v)) bad(field, "must be in " + r.text() + ", got " + num(v));
  return v;
}

// A float array of shape (N,) (cols = 0) or (N, cols), all entries finite, flattened.
std::vector<double> reals(const std::string& field, const F64& a, int cols = 0) {
  const bool ok = cols == 0 ? a.ndim() == 1 : a.ndim() == 2 && a.shape(1) == cols;
  if (!ok) bad(field, cols == 0 ? "must be a 1-d float array" : "must be a float array of shape (N, " + std::to_string(cols) + ")");
  std::vector<double> out(a.data(), a.data() + a.size());
  for (double v : out)
    if (!std::isfinite(v)) bad(field, "must be finite (no NaN or inf)");
  return out;
}

// An integer array of shape (N,) or (N, cols), entries in [lo, hi), flattened.
std::vector<int64_t> ints64(const std::string& field, const I64& a, int64_t lo, int64_t hi, int cols = 0) {
  const bool ok = cols == 0 ? a.ndim() == 1 : a.ndim() == 2 && a.shape(1) == cols;
  if (!ok) bad(field, cols == 0 ? "must be a 1-d integer array" : "must be an integer array of shape (N, " + std::to_string(cols) + ")");
  std::vector<int64_t> out(a.data(), a.data() + a.size());
  for (int64_t v : out)
    if (v < lo || v >= hi)
      bad(field, "entry " + std::to_string(v) + " out of [" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
  return out;
}

std::vector<int> ints(const std::string& field, const I64& a, int64_t lo, int64_t hi, int cols = 0) {
  const std::vector<int64_t> v = ints64(field, a, lo, hi, cols);
  return std::vector<int>(v.begin(), v.end());
}

void in_range(const std::string& field, const std::vector<int>& v, int lo, int hi) {
  for (int x : v)
    if (x < lo || x >= hi)
      bad(field, "entry " + std::to_string(x) + " out of [" + std::to_string(lo) + ", " + std::to_string(hi) + ")");
}

void expect_size(const std::string& field, size_t got, size_t want) {
  if (got != want) bad(field, "has " + std::to_string(got) + " entries, expected " + std::to_string(want));
}

constexpr int kMaxTheta = 128;  // the largest dual-number capacity (DesignEvaluator::run)

auv::PackItem make_pack_item(int segment, bool battery, int len_idx, int pos_idx, double length, double radius,
                        double mass, double density, double fraction, double specific_energy) {
  if (segment < 0) bad("PackItem.segment", "must be >= 0");
  if (pos_idx < 0) bad("PackItem.pos_idx", "must be >= 0");
  if (battery ? len_idx < 0 : len_idx != -1)
    bad("PackItem.len_idx", battery ? "a battery needs its θ length (>= 0)" : "must be -1 for the bay");
  const std::string p = "PackItem.";  // the bay's sizes or the battery model; the other's are 0
  real(p + "length", length, battery ? kNonNegative : kPositive);
  real(p + "radius", radius, battery ? kNonNegative : kPositive);
  real(p + "mass", mass, kNonNegative);
  real(p + "density", density, battery ? kPositive : kNonNegative);
  real(p + "fraction", fraction, battery ? kUnitOpenLow : kUnitClosed);
  real(p + "specific_energy", specific_energy, kNonNegative);
  return {segment, battery, len_idx, pos_idx, length, radius, mass, density, fraction, specific_energy};
}

auv::ThrusterSpec make_thruster_spec(int mode, int segment, int pos_idx, int angle_idx, double mass, double volume) {
  if (mode < 0 || mode > 2) bad("ThrusterSpec.mode", "must be 0 (main), 1 (on top) or 2 (mirrored pair), got " + std::to_string(mode));
  if (segment < 0) bad("ThrusterSpec.segment", "must be >= 0");
  if (pos_idx < 0) bad("ThrusterSpec.pos_idx", "must be >= 0");
  if (angle_idx < 0) bad("ThrusterSpec.angle_idx", "must be >= 0");
  return {mode, segment, pos_idx, angle_idx, real("ThrusterSpec.mass", mass, kNonNegative),
          real("ThrusterSpec.volume", volume, kNonNegative)};
}

auv::MeshTemplate make_mesh_template(const F64& local, const I64& vertex_element, const I64& faces) {
  auv::MeshTemplate t;
  t.local = reals("MeshTemplate.local", local, 3);
  t.V = int64_t(t.local.size() / 3);
  if (t.V < 3) bad("MeshTemplate.local", "needs >= 3 vertices");
  t.vertex_element = ints("MeshTemplate.vertex_element", vertex_element, 0, std::numeric_limits<int>::max());
  expect_size("MeshTemplate.vertex_element", t.vertex_element.size(), t.V);
  t.faces = ints64("MeshTemplate.faces", faces, 0, t.V, 3);
  t.F = int64_t(t.faces.size() / 3);
  if (t.F < 1) bad("MeshTemplate.faces", "needs >= 1 triangle");
  return t;
}

auv::Rings make_rings(int points_per_ring, const F64& u, const F64& rho, const I64& element, const I64& band_a,
                 const I64& band_b, const I64& band_element) {
  auv::Rings r;
  if (points_per_ring < 3) bad("Rings.points_per_ring", "must be >= 3, got " + std::to_string(points_per_ring));
  r.points_per_ring = points_per_ring;
  r.u = reals("Rings.u", u);
  r.rho = reals("Rings.rho", rho);
  const int64_t n = int64_t(r.u.size()), big = std::numeric_limits<int>::max();
  expect_size("Rings.rho", r.rho.size(), n);
  r.element = ints("Rings.element", element, 0, big);
  expect_size("Rings.element", r.element.size(), n);
  r.band_a = ints("Rings.band_a", band_a, 0, n);
  r.band_b = ints("Rings.band_b", band_b, 0, n);
  r.band_element = ints("Rings.band_element", band_element, 0, big);
  expect_size("Rings.band_b", r.band_b.size(), r.band_a.size());
  expect_size("Rings.band_element", r.band_element.size(), r.band_a.size());
  return r;
}

auv::PressureHull make_pressure_hull(double pressure, double density, double yield_strength, double youngs, double poisson,
                                double fair_density, double fair_thickness, bool finite_length, bool hemi,
                                double knockdown, double cap_knockdown) {
  const std::string p = "PressureHull.";
  return {real(p + "pressure", pressure, kNonNegative),
          real(p + "density", density, kNonNegative),
          real(p + "yield_strength", yield_strength, kPositive),
          real(p + "youngs", youngs, kPositive),
          real(p + "poisson", poisson, Range{0, 0.5, false, true}),
          real(p + "fair_density", fair_density, kNonNegative),
          real(p + "fair_thickness", fair_thickness, kNonNegative),
          finite_length,
          hemi,
          real(p + "knockdown", knockdown, kUnitOpenLow),
          real(p + "cap_knockdown", cap_knockdown, kUnitOpenLow)};
}

auv::Smoothing make_smoothing(double rel, double softplus_beta, double softplus_threshold) {
  return {real("Smoothing.rel", rel, Range{0, 1, true, true}), real("Smoothing.softplus_beta", softplus_beta, kPositive),
          real("Smoothing.softplus_threshold", softplus_threshold, kPositive)};
}

auv::HullWrench make_hull_wrench(bool per_triangle, bool resistance, bool ittc, bool hoerner, double prismatic_ref,
                            bool taper_drag, double taper_front_cd, double taper_base_cd, double tail_min_fineness,
                            const F64& curves, const F64& resist_params, double nu_k, double front_cp, double base_cp,
                            double app_cd, double re_min, double drag_scale) {
  const std::string p = "HullWrench.";
  auv::HullWrench h;
  h.per_triangle = per_triangle, h.resistance = resistance, h.ittc = ittc, h.hoerner = hoerner;
  h.prismatic_ref = real(p + "prismatic_ref", prismatic_ref, kUnitClosed);
  h.taper_drag = taper_drag;
  h.taper_front_cd = real(p + "taper_front_cd", taper_front_cd, kNonNegative);
  h.taper_base_cd = real(p + "taper_base_cd", taper_base_cd, kNonNegative);
  h.tail_min_fineness = real(p + "tail_min_fineness", tail_min_fineness, kNonNegative);
  const std::vector<double> cv = reals(p + "curves", curves);
  if (cv.size() != size_t(auv::kCurvesLen) && cv.size() != size_t(auv::kCurvesLenFront))
    bad(p + "curves", "must have 10 or 12 entries (core.sim.curves.DragCurves.as_array), got " + std::to_string(cv.size()));
  h.curves = auv::curves_from(cv.data(), int64_t(cv.size()));
  const std::vector<double> rp = reals(p + "resist_params", resist_params);
  expect_size(p + "resist_params", rp.size(), 3);
  if (!(rp[0] > 0.0 && rp[1] > 0.0 && rp[1] < rp[2] && rp[2] <= 1.0))
    bad(p + "resist_params", "need v_eps > 0 and 0 < m0 < m1 <= 1 (core.sim.resistance.resistance_params)");
  h.rp = {rp[0], rp[1], rp[2]};
  h.nu_k = real(p + "nu_k", nu_k, kPositive);
  h.front_cp = real(p + "front_cp", front_cp, kNonNegative);
  h.base_cp = real(p + "base_cp", base_cp, kNonNegative);
  h.app_cd = real(p + "app_cd", app_cd, kNonNegative);
  h.re_min = real(p + "re_min", re_min, kPositive);
  h.drag_scale = real(p + "drag_scale", drag_scale, kNonNegative);
  return h;
}

auv::FinSizing make_fins(bool on, double margin, double position, double cla, double panel_aspect, double kf, double arm_floor) {
  const std::string p = "FinSizing.";
  const Range any = kFinite;
  return {on,
          real(p + "margin", margin, any),
          real(p + "position", position, kUnitClosed),
          real(p + "cla", cla, on ? kPositive : any),
          real(p + "panel_aspect", panel_aspect, on ? kPositive : any),
          real(p + "kf", kf, on ? Range{1, kInf, false, true} : any),
          real(p + "arm_floor", arm_floor, on ? kPositive : any)};
}

auv::Mission make_mission(double rho, double g, double transit_m, double charge_s, double eta, double core_w,
                     double sonar_w, double swath, double overlap, double usable, double mass_limit, double wh_to_j) {
  const std::string p = "Mission.";
  return {real(p + "rho", rho, Range{0, 1e6, true, false}),
          real(p + "g", g, Range{0, 1e3, true, false}),
          real(p + "transit_m", transit_m, kNonNegative),
          real(p + "charge_s", charge_s, kNonNegative),
          real(p + "eta", eta, kUnitOpenLow),
          real(p + "core_w", core_w, kNonNegative),
          real(p + "sonar_w", sonar_w, kNonNegative),
          real(p + "swath", swath, kPositive),
          real(p + "overlap", overlap, kUnitOpenHigh),
          real(p + "usable", usable, kUnitOpenLow),
          real(p + "mass_limit", mass_limit, kPositive),
          real(p + "wh_to_j", wh_to_j, kPositive)};
}

auv::Propulsion make_propulsion(bool thrust_speed, bool thrust_axial, bool power_limit, double tau_abs, double sign_eps,
                           double inflow_delta, double inflow_guard) {
  const std::string p = "Propulsion.";
  return {thrust_speed, thrust_axial, power_limit, real(p + "tau_abs", tau_abs, kPositive),
          real(p + "sign_eps", sign_eps, kPositive), real(p + "inflow_delta", inflow_delta, kPositive),
          real(p + "inflow_guard", inflow_guard, kNonNegative)};
}

auv::Objective make_objective(double lam, double tau_s, double scale, double bg_min_fraction) {
  const std::string p = "Objective.";
  return {real(p + "lam", lam, kNonNegative), real(p + "tau_s", tau_s, kPositive),
          real(p + "scale", scale, kPositive), real(p + "bg_min_fraction", bg_min_fraction, kNonNegative)};
}

// The whole model: the parts above, the θ layout and the indices tying them together, checked
// against each other.
auv::DesignModel make_design_model(const F64& lower, const F64& span, const I64& positive, const I64& kind,
                              const I64& len_idx, const I64& rad_idx, const I64& groups, const auv::MeshTemplate& mesh,
                              const auv::Rings& rings, const auv::PressureHull& hull, const auv::Smoothing& smooth,
                              const std::vector<auv::PackItem>& items, const std::vector<auv::ThrusterSpec>& thrusters,
                              const I64& row_thrust_t, const I64& row_thrust_s, const F64& row_disk, const F64& row_body,
                              const F64& row_pmax, const auv::HullWrench& hydro, const auv::FinSizing& fins,
                              const auv::Mission& mission, const auv::Propulsion& propulsion, int v_transit_idx,
                              int v_survey_idx, const I64& eq_t, const I64& eq_s, const auv::Objective& objective,
                              int n_fit) {
  const std::string p = "DesignModel.";
  auv::DesignModel M;
  M.lower = reals(p + "lower", lower);
  M.n = int(M.lower.size());
  if (M.n < 1 || M.n > kMaxTheta) bad(p + "lower", "θ must have 1 to 128 entries, got " + std::to_string(M.n));
  M.span = reals(p + "span", span);
  expect_size(p + "span", M.span.size(), M.n);
  for (int v : ints(p + "positive", positive, 0, 2)) M.positive.push_back(char(v));
  expect_size(p + "positive", M.positive.size(), M.n);

  M.kind = ints(p + "kind", kind, 0, 3);
  M.S = int(M.kind.size());
  bool chain = M.S >= 3 && M.kind.front() == auv::kNose && M.kind.back() == auv::kTail;
  for (int s = 1; chain && s < M.S - 1; ++s) chain = M.kind[s] == auv::kHull;
  if (!chain) bad(p + "kind", "the chain must be nose (0), 1+ hull (1), tail (2)");
  M.len_idx = ints(p + "len_idx", len_idx, 0, M.n);
  expect_size(p + "len_idx", M.len_idx.size(), M.S);
  M.rad_idx = ints(p + "rad_idx", rad_idx, 0, M.n);
  expect_size(p + "rad_idx", M.rad_idx.size(), M.S - 1);
  const std::vector<int> g = ints(p + "groups", groups, 0, M.S, 2);
  for (size_t i = 0; i + 1 < g.size(); i += 2) {
    if (g[i] > g[i + 1]) bad(p + "groups", "each run needs first <= last");
    M.groups.push_back({g[i], g[i + 1]});
  }

  M.mesh = mesh;
  in_range(p + "mesh.vertex_element", M.mesh.vertex_element, 0, M.S);
  M.rings = rings;
  in_range(p + "rings.element", M.rings.element, 0, M.S);
  in_range(p + "rings.band_element", M.rings.band_element, 0, M.S);
  M.hull = hull;
  M.smooth = smooth;

  M.items = items;
  for (size_t i = 0; i < M.items.size(); ++i) {
    const auv::PackItem& it = M.items[i];
    const std::string f = p + "items[" + std::to_string(i) + "]";
    if (it.segment >= M.S) bad(f + ".segment", "out of [0, " + std::to_string(M.S) + ")");
    if (i > 0 && it.segment < M.items[i - 1].segment) bad(f + ".segment", "the items must be sorted by segment");
    if (it.len_idx >= M.n) bad(f + ".len_idx", "out of [-1, " + std::to_string(M.n) + ")");
    if (it.pos_idx >= M.n) bad(f + ".pos_idx", "out of [0, " + std::to_string(M.n) + ")");
  }
  M.thrusters = thrusters;
  size_t n_rows = 0;
  for (size_t i = 0; i < M.thrusters.size(); ++i) {
    const auv::ThrusterSpec& t = M.thrusters[i];
    const std::string f = p + "thrusters[" + std::to_string(i) + "]";
    if (t.segment >= M.S) bad(f + ".segment", "out of [0, " + std::to_string(M.S) + ")");
    if (t.pos_idx >= M.n) bad(f + ".pos_idx", "out of [0, " + std::to_string(M.n) + ")");
    if (t.angle_idx >= M.n) bad(f + ".angle_idx", "out of [0, " + std::to_string(M.n) + ")");
    n_rows += t.mode == 2 ? 2 : 1;
  }
  M.row_thrust_t = ints(p + "row_thrust_t", row_thrust_t, 0, M.n);
  M.row_thrust_s = ints(p + "row_thrust_s", row_thrust_s, 0, M.n);
  M.row_disk = reals(p + "row_disk", row_disk);
  M.row_body = reals(p + "row_body", row_body);
  M.row_pmax = reals(p + "row_pmax", row_pmax);
  expect_size(p + "row_thrust_t", M.row_thrust_t.size(), n_rows);
  expect_size(p + "row_thrust_s", M.row_thrust_s.size(), n_rows);
  expect_size(p + "row_disk", M.row_disk.size(), n_rows);
  expect_size(p + "row_body", M.row_body.size(), n_rows);
  expect_size(p + "row_pmax", M.row_pmax.size(), n_rows);
  for (double a : M.row_disk)
    if (!(a > 0.0)) bad(p + "row_disk", "entries must be > 0 m^2");
  for (double d : M.row_body)
    if (!(d >= 0.0)) bad(p + "row_body", "entries must be >= 0 m");
  for (double w : M.row_pmax)
    if (!(w > 0.0)) bad(p + "row_pmax", "entries must be > 0 W");

  M.hydro = hydro;
  M.fins = fins;
  M.mission = mission;
  M.propulsion = propulsion;
  if (v_transit_idx < 0 || v_transit_idx >= M.n) bad(p + "v_transit_idx", "out of [0, " + std::to_string(M.n) + ")");
  if (v_survey_idx < 0 || v_survey_idx >= M.n) bad(p + "v_survey_idx", "out of [0, " + std::to_string(M.n) + ")");
  M.v_transit_idx = v_transit_idx, M.v_survey_idx = v_survey_idx;
  M.eq_t = ints(p + "eq_t", eq_t, 0, 6);
  M.eq_s = ints(p + "eq_s", eq_s, 0, 6);
  M.objective = objective;

  // one value-only pass checks the stated fit count against the model's own
  std::vector<double> th(M.n);
  for (int i = 0; i < M.n; ++i) th[i] = M.lower[i] + 0.5 * M.span[i];
  const auto v = auv::vehicle<double>(M, th.data());
  if (n_fit != int(v.fit.size()))
    bad(p + "n_fit", "is " + std::to_string(n_fit) + ", the model has " + std::to_string(v.fit.size()));
  M.n_fit = n_fit;
  return M;
}

py::array_t<double> as_array(const std::vector<double>& v) { return py::array_t<double>(py::ssize_t(v.size()), v.data()); }

// NLopt's C library, loaded once from the file the Python nlopt module uses (nlopt_c.hpp).
struct Nlopt {
  explicit Nlopt(const std::string& path) : path(path) {
    try {
      api = auv::NloptApi::load(path);
    } catch (const std::runtime_error& e) {
      throw py::value_error(std::string("path: ") + e.what());
    }
  }
  std::string path;
  auv::NloptApi api;
  std::string version() const {
    int a = 0, b = 0, c = 0;
    api.version(&a, &b, &c);
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  }
};

auv::DriverOptions make_driver_options(int algorithm, int max_eval, double xtol_rel, double ftol_rel,
                                       std::optional<double> max_time_s, std::optional<int> stall_iters,
                                       double stall_rtol, double stall_violation) {
  const std::string p = "SlsqpOptions.";
  if (max_eval < 1) bad(p + "max_eval", "must be >= 1, got " + std::to_string(max_eval));
  if (!(xtol_rel >= 0.0) || !(ftol_rel >= 0.0)) bad(p + "xtol_rel, ftol_rel", "must be >= 0");
  if (stall_iters && *stall_iters < 1) bad(p + "stall_iters", "must be >= 1 or None");
  if (!(stall_rtol >= 0.0) || !(stall_violation >= 0.0)) bad(p + "stall_rtol, stall_violation", "must be >= 0");
  auv::DriverOptions o;
  o.algorithm = algorithm;
  o.max_eval = max_eval;
  o.xtol_rel = xtol_rel;
  o.ftol_rel = ftol_rel;
  o.max_time_s = max_time_s ? std::max(*max_time_s, 0.0) : -1.0;  // set (≤ 0: NLopt's "no limit") or not
  o.stall_iters = stall_iters ? *stall_iters : -1;
  o.stall_rtol = stall_rtol;
  o.stall_violation = stall_violation;
  return o;
}

class DesignEvaluator {
 public:
  explicit DesignEvaluator(const auv::DesignModel& model) : M_(model) {}

  int rows() const { return M_.rows(); }
  int n() const { return M_.n; }

  // (y [rows], J [rows, n] or None): J = dy/dx.
  py::tuple evaluate(const py::object& x_obj, bool jacobian) {
    const std::vector<double> x = x_of(x_obj);
    const int R = M_.rows();
    F64 y(R);
    if (!jacobian) {
      std::vector<double> out(R);
      checked([&] {
        py::gil_scoped_release nogil;
        eval_rows(x.data(), false, out.data(), nullptr);
      });
      std::copy(out.begin(), out.end(), y.mutable_data());
      return py::make_tuple(y, py::none());
    }
    F64 J({py::ssize_t(R), py::ssize_t(M_.n)});
    checked([&] {
      py::gil_scoped_release nogil;
      eval_rows(x.data(), true, y.mutable_data(), J.mutable_data());
    });
    return py::make_tuple(y, J);
  }

 // [mass, volume, energy_wh, drag_1ms, fit...] at x (design_eval.hpp summary).
  F64 vehicle_summary(const py::object& x_obj) {
    const std::vector<double> x = x_of(x_obj);
    std::vector<double> out;
    checked([&] {
      const std::vector<double> th = theta_of(x.data());
      py::gil_scoped_release nogil;
      out = auv::summary(M_, th.data(), sc_);
    });
    F64 a(py::ssize_t(out.size()));
    std::copy(out.begin(), out.end(), a.mutable_data());
    return a;
  }

  // The guarded SLSQP run of core.design.slsqp.minimize on this evaluation, the whole loop in
  // C++ (slsqp_driver.hpp), the GIL released but for `should_stop`.
  auv::DriverResult minimize(const Nlopt& nlopt, const py::object& x0, const py::object& lower,
                             const py::object& upper, const py::object& eq_tol, const py::object& ineq_tol,
                             std::vector<std::string> names, const auv::DriverOptions& options,
                             const py::object& should_stop) {
    const std::vector<double> x = x_of(x0), lo = vec(lower, "lower"), hi = vec(upper, "upper");
    const std::vector<double> te = any_vec(eq_tol), ti = any_vec(ineq_tol);
    if (int(te.size() + ti.size()) + 1 != M_.rows())
      bad("eq_tol, ineq_tol", "must have " + std::to_string(M_.rows() - 1) + " entries together (the constraint rows)");
    if (int(names.size()) != M_.n) bad("names", "must name the " + std::to_string(M_.n) + " entries of theta");
    auv::StopFn stop;
    if (!should_stop.is_none()) {
      stop = [&should_stop] {
        py::gil_scoped_acquire gil;
        return should_stop().cast<bool>();
      };
    }
    const int R = M_.rows(), n = M_.n;
    auv::RowsFn rows = [this, R, n](const double* xp, bool grad, auv::Point& p) {
      p.y.resize(R);
      p.grad = grad;
      if (grad) p.J.resize(size_t(R) * n);
      eval_rows(xp, grad, p.y.data(), grad ? p.J.data() : nullptr);
    };
    auv::SlsqpDriver driver(nlopt.api, rows, n, int(te.size()), int(ti.size()), lo, hi, te, ti, std::move(names),
                            stop, options);
    py::gil_scoped_release nogil;
    return driver.minimize(x);
  }

 private:
  template <class Fn>
  static void checked(Fn&& fn) {  // an evaluation error as ValueError("theta[k]: ..." or "x: ...")
    try {
      fn();
    } catch (const auv::EvaluationError& e) {
      throw py::value_error((e.index >= 0 ? "theta[" + std::to_string(e.index) + "]" : std::string("x")) + ": " +
                            e.message);
    }
  }

  std::vector<double> x_of(const py::object& x_obj) const { return vec(x_obj, "x"); }

  std::vector<double> vec(const py::object& obj, const char* name) const {
    F64 x = F64::ensure(obj);
    if (!x || x.ndim() != 1 || x.shape(0) != M_.n) {
      PyErr_Clear();
      throw py::value_error(std::string(name) + ": must be a float array of shape (" + std::to_string(M_.n) + ",)");
    }
    return std::vector<double>(x.data(), x.data() + M_.n);
  }

  static std::vector<double> any_vec(const py::object& obj) {
    F64 x = F64::ensure(obj);
    if (!x || x.ndim() != 1) {
      PyErr_Clear();
      throw py::value_error("tolerances: must be 1-d float arrays");
    }
    return std::vector<double>(x.data(), x.data() + x.shape(0));
  }

  // θ = lower + x·span, checked: finite, and > 0 where the layout says so (throws EvaluationError)
  std::vector<double> theta_of(const double* xp) const {
    std::vector<double> th(M_.n);
    for (int i = 0; i < M_.n; ++i) {
      th[i] = M_.lower[i] + xp[i] * M_.span[i];
      if (!std::isfinite(th[i])) throw auv::EvaluationError{i, "must be finite"};
      if (M_.positive[i] && !(th[i] > 0.0)) throw auv::EvaluationError{i, "must be > 0 (allowed range (0, inf) m)"};
    }
    return th;
  }

  // The rows y at x, and J = dy/dx [rows, n] if `jacobian` (no GIL needed)
  void eval_rows(const double* x, bool jacobian, double* y, double* J) {
    const std::vector<double> th = theta_of(x);
    if (!jacobian) auv::rows<double>(M_, th.data(), sc_, y);
    else if (M_.n <= 16) run<16>(th, y, J);
    else if (M_.n <= 32) run<32>(th, y, J);
    else if (M_.n <= 64) run<64>(th, y, J);
    else run<128>(th, y, J);
  }

  template <int N>
  void run(const std::vector<double>& th, double* y, double* J) {
    std::vector<auv::Dual<N>> t(M_.n), out(M_.rows());
    for (int i = 0; i < M_.n; ++i) {
      t[i].v = th[i];
      t[i].d[i] = M_.span[i];  // dθ_i/dx_i
    }
    auv::rows(M_, t.data(), sc_, out.data());
    for (int r = 0; r < M_.rows(); ++r) {
      y[r] = out[r].v;
      for (int i = 0; i < M_.n; ++i) J[r * M_.n + i] = out[r].d[i];
    }
  }

  auv::DesignModel M_;
  auv::Scratch sc_;
};

}  // namespace

void bind_design(py::module_& m) {
  using auv::DesignModel, auv::PackItem, auv::ThrusterSpec, auv::MeshTemplate, auv::Rings, auv::PressureHull,
      auv::Smoothing, auv::HullWrench, auv::FinSizing, auv::Mission, auv::Propulsion, auv::Objective;
  using py::arg;
  py::class_<PackItem>(m, "PackItem", "The bay or a battery, in packing order within its hull segment.")
      .def(py::init(&make_pack_item), arg("segment"), arg("battery"), arg("len_idx"), arg("pos_idx"), arg("length") = 0.0,
           arg("radius") = 0.0, arg("mass") = 0.0, arg("density") = 0.0, arg("fraction") = 0.0,
           arg("specific_energy") = 0.0)
      .def_readonly("segment", &PackItem::segment)
      .def_readonly("battery", &PackItem::battery)
      .def_readonly("len_idx", &PackItem::len_idx)
      .def_readonly("pos_idx", &PackItem::pos_idx)
      .def_readonly("length", &PackItem::length)
      .def_readonly("radius", &PackItem::radius)
      .def_readonly("mass", &PackItem::mass)
      .def_readonly("density", &PackItem::density)
      .def_readonly("fraction", &PackItem::fraction)
      .def_readonly("specific_energy", &PackItem::specific_energy);
  py::class_<ThrusterSpec>(m, "ThrusterSpec", "A thruster (mode 0: main; 1: on top; 2: a mirrored pair).")
      .def(py::init(&make_thruster_spec), arg("mode"), arg("segment"), arg("pos_idx"), arg("angle_idx"), arg("mass"),
           arg("volume"))
      .def_readonly("mode", &ThrusterSpec::mode)
      .def_readonly("segment", &ThrusterSpec::segment)
      .def_readonly("pos_idx", &ThrusterSpec::pos_idx)
      .def_readonly("angle_idx", &ThrusterSpec::angle_idx)
      .def_readonly("mass", &ThrusterSpec::mass)
      .def_readonly("volume", &ThrusterSpec::volume);
  py::class_<MeshTemplate>(m, "MeshTemplate", "The hull mesh in unit-cage coordinates (core.geometry.cage).")
      .def(py::init(&make_mesh_template), arg("local"), arg("vertex_element"), arg("faces"))
      .def_readonly("V", &MeshTemplate::V)
      .def_readonly("F", &MeshTemplate::F);
  py::class_<Rings>(m, "Rings", "The frusta mass model's rings (core.geometry.frusta.hull_stations).")
      .def(py::init(&make_rings), arg("points_per_ring"), arg("u"), arg("rho"), arg("element"), arg("band_a"),
           arg("band_b"), arg("band_element"))
      .def_readonly("points_per_ring", &Rings::points_per_ring);
  py::class_<PressureHull>(m, "PressureHull", "The pressure hull's rules and materials, the fairings'.")
      .def(py::init(&make_pressure_hull), arg("pressure"), arg("density"), arg("yield_strength"), arg("youngs"), arg("poisson"),
           arg("fair_density"), arg("fair_thickness"), arg("finite_length"), arg("hemi"), arg("knockdown"),
           arg("cap_knockdown"))
      .def_readonly("pressure", &PressureHull::pressure)
      .def_readonly("density", &PressureHull::density)
      .def_readonly("yield_strength", &PressureHull::yield_strength)
      .def_readonly("youngs", &PressureHull::youngs)
      .def_readonly("poisson", &PressureHull::poisson)
      .def_readonly("fair_density", &PressureHull::fair_density)
      .def_readonly("fair_thickness", &PressureHull::fair_thickness)
      .def_readonly("finite_length", &PressureHull::finite_length)
      .def_readonly("hemi", &PressureHull::hemi)
      .def_readonly("knockdown", &PressureHull::knockdown)
      .def_readonly("cap_knockdown", &PressureHull::cap_knockdown);
  py::class_<Smoothing>(m, "Smoothing", "The kinks' smoothing constants.")
      .def(py::init(&make_smoothing), arg("rel"), arg("softplus_beta"), arg("softplus_threshold"))
      .def_readonly("rel", &Smoothing::rel)
      .def_readonly("softplus_beta", &Smoothing::softplus_beta)
      .def_readonly("softplus_threshold", &Smoothing::softplus_threshold);
  py::class_<HullWrench>(m, "HullWrench", "The preset's hull wrench (core.physics.Hydro).")
      .def(py::init(&make_hull_wrench), arg("per_triangle"), arg("resistance"), arg("ittc"), arg("hoerner"),
           arg("prismatic_ref"), arg("taper_drag"), arg("taper_front_cd"), arg("taper_base_cd"),
           arg("tail_min_fineness"), arg("curves"), arg("resist_params"), arg("nu_k"), arg("front_cp"),
           arg("base_cp"), arg("app_cd"), arg("re_min"), arg("drag_scale"))
      .def_readonly("per_triangle", &HullWrench::per_triangle)
      .def_readonly("resistance", &HullWrench::resistance)
      .def_readonly("ittc", &HullWrench::ittc)
      .def_readonly("hoerner", &HullWrench::hoerner)
      .def_readonly("prismatic_ref", &HullWrench::prismatic_ref)
      .def_readonly("taper_drag", &HullWrench::taper_drag)
      .def_readonly("taper_front_cd", &HullWrench::taper_front_cd)
      .def_readonly("taper_base_cd", &HullWrench::taper_base_cd)
      .def_readonly("tail_min_fineness", &HullWrench::tail_min_fineness)
      .def_readonly("nu_k", &HullWrench::nu_k)
      .def_readonly("front_cp", &HullWrench::front_cp)
      .def_readonly("base_cp", &HullWrench::base_cp)
      .def_readonly("app_cd", &HullWrench::app_cd)
      .def_readonly("re_min", &HullWrench::re_min)
      .def_readonly("drag_scale", &HullWrench::drag_scale);
  py::class_<FinSizing>(m, "FinSizing", "Cruciform fins sized by the static margin (eq. M49).")
      .def(py::init(&make_fins), arg("on"), arg("margin"), arg("position"), arg("cla"), arg("panel_aspect"), arg("kf"),
           arg("arm_floor"))
      .def_readonly("on", &FinSizing::on)
      .def_readonly("margin", &FinSizing::margin)
      .def_readonly("position", &FinSizing::position)
      .def_readonly("cla", &FinSizing::cla)
      .def_readonly("panel_aspect", &FinSizing::panel_aspect)
      .def_readonly("kf", &FinSizing::kf)
      .def_readonly("arm_floor", &FinSizing::arm_floor);
  py::class_<Mission>(m, "Mission", "The task's constants: water, g, the sortie, the mass limit.")
      .def(py::init(&make_mission), arg("rho"), arg("g"), arg("transit_m"), arg("charge_s"), arg("eta"), arg("core_w"),
           arg("sonar_w"), arg("swath"), arg("overlap"), arg("usable"), arg("mass_limit"), arg("wh_to_j"))
      .def_readonly("rho", &Mission::rho)
      .def_readonly("g", &Mission::g)
      .def_readonly("transit_m", &Mission::transit_m)
      .def_readonly("charge_s", &Mission::charge_s)
      .def_readonly("eta", &Mission::eta)
      .def_readonly("core_w", &Mission::core_w)
      .def_readonly("sonar_w", &Mission::sonar_w)
      .def_readonly("swath", &Mission::swath)
      .def_readonly("overlap", &Mission::overlap)
      .def_readonly("usable", &Mission::usable)
      .def_readonly("mass_limit", &Mission::mass_limit)
      .def_readonly("wh_to_j", &Mission::wh_to_j);
  py::class_<Propulsion>(m, "Propulsion", "The thruster power model and its smoothing (core.sim.thruster).")
      .def(py::init(&make_propulsion), arg("thrust_speed"), arg("thrust_axial"), arg("power_limit"), arg("tau_abs"),
           arg("sign_eps"), arg("inflow_delta"), arg("inflow_guard"))
      .def_readonly("thrust_speed", &Propulsion::thrust_speed)
      .def_readonly("thrust_axial", &Propulsion::thrust_axial)
      .def_readonly("power_limit", &Propulsion::power_limit)
      .def_readonly("tau_abs", &Propulsion::tau_abs)
      .def_readonly("sign_eps", &Propulsion::sign_eps)
      .def_readonly("inflow_delta", &Propulsion::inflow_delta)
      .def_readonly("inflow_guard", &Propulsion::inflow_guard);
  py::class_<Objective>(m, "Objective", "Eq. (14)'s constants and the rows' scales.")
      .def(py::init(&make_objective), arg("lam"), arg("tau_s"), arg("scale"), arg("bg_min_fraction"))
      .def_readonly("lam", &Objective::lam)
      .def_readonly("tau_s", &Objective::tau_s)
      .def_readonly("scale", &Objective::scale)
      .def_readonly("bg_min_fraction", &Objective::bg_min_fraction);
  py::class_<DesignModel>(m, "DesignModel", "Everything fixed for one topology and one task, checked once.")
      .def(py::init(&make_design_model), arg("lower"), arg("span"), arg("positive"), arg("kind"), arg("len_idx"),
           arg("rad_idx"), arg("groups"), arg("mesh"), arg("rings"), arg("hull"), arg("smoothing"), arg("items"),
           arg("thrusters"), arg("row_thrust_t"), arg("row_thrust_s"), arg("row_disk"), arg("row_body"),
           arg("row_pmax"), arg("hydro"), arg("fins"), arg("mission"), arg("propulsion"), arg("v_transit_idx"),
           arg("v_survey_idx"), arg("eq_t"), arg("eq_s"), arg("objective"), arg("n_fit"))
      .def_readonly("n", &DesignModel::n)
      .def_readonly("S", &DesignModel::S)
      .def_readonly("n_fit", &DesignModel::n_fit)
      .def_property_readonly("rows", &DesignModel::rows)
      .def_property_readonly("lower", [](const DesignModel& M) { return as_array(M.lower); })
      .def_property_readonly("span", [](const DesignModel& M) { return as_array(M.span); })
      .def_readonly("items", &DesignModel::items)
      .def_readonly("thrusters", &DesignModel::thrusters)
      .def_readonly("mesh", &DesignModel::mesh)
      .def_readonly("rings", &DesignModel::rings)
      .def_readonly("hull", &DesignModel::hull)
      .def_readonly("smoothing", &DesignModel::smooth)
      .def_readonly("hydro", &DesignModel::hydro)
      .def_readonly("fins", &DesignModel::fins)
      .def_readonly("mission", &DesignModel::mission)
      .def_readonly("propulsion", &DesignModel::propulsion)
      .def_readonly("objective", &DesignModel::objective);
  py::class_<DesignEvaluator>(m, "DesignEvaluator",
                              "One topology's design evaluation (objective, trims, constraints) and its "
                              "Jacobian w.r.t. x, built from a DesignModel (core/design/native.py).")
      .def(py::init<const DesignModel&>(), arg("model"))
      .def_property_readonly("rows", &DesignEvaluator::rows)
      .def_property_readonly("n", &DesignEvaluator::n)
      .def("evaluate", &DesignEvaluator::evaluate, arg("x"), arg("jacobian"),
           "(y[rows], J[rows, n] or None) at x (θ = lower + x·span).")
      .def("vehicle_summary", &DesignEvaluator::vehicle_summary, arg("x"),
           "[mass, volume, battery energy (Wh), drag at 1 m/s (N), fit rows...] at x.")
      .def("minimize", &DesignEvaluator::minimize, arg("nlopt"), arg("x0"), arg("lower"), arg("upper"), arg("eq_tol"),
           arg("ineq_tol"), arg("names"), arg("options"), arg("should_stop") = py::none(),
           "core.design.slsqp.minimize's guarded SLSQP run with the loop in C++ (slsqp_driver.hpp).");
  py::class_<Nlopt>(m, "Nlopt", "NLopt's C library, loaded from the Python nlopt module's file (nlopt_c.hpp).")
      .def(py::init<const std::string&>(), arg("path"))
      .def_readonly("path", &Nlopt::path)
      .def_property_readonly("version", &Nlopt::version);
  py::class_<auv::DriverOptions>(m, "SlsqpOptions", "The driver's stopping rules (core.design.slsqp.minimize's).")
      .def(py::init(&make_driver_options), arg("algorithm"), arg("max_eval"), arg("xtol_rel"), arg("ftol_rel"),
           arg("max_time_s") = py::none(), arg("stall_iters") = py::none(), arg("stall_rtol") = 1e-4,
           arg("stall_violation") = 1e-3)
      .def_readonly("max_eval", &auv::DriverOptions::max_eval)
      .def_readonly("stall_iters", &auv::DriverOptions::stall_iters);
  py::class_<auv::DriverResult>(m, "SlsqpRun", "One run's outcome, in core.design.slsqp.OptimizeResult's fields.")
      .def_property_readonly("x", [](const auv::DriverResult& r) { return as_array(r.x); })
      .def_readonly("fun", &auv::DriverResult::fun)
      .def_readonly("success", &auv::DriverResult::success)
      .def_readonly("status", &auv::DriverResult::status)
      .def_readonly("message", &auv::DriverResult::message)
      .def_readonly("nit", &auv::DriverResult::nit)
      .def_readonly("nfev", &auv::DriverResult::nfev)
      .def_readonly("maxcv", &auv::DriverResult::maxcv)
      .def_property_readonly("reason", [](const auv::DriverResult& r) -> py::object {
        return r.has_reason ? py::object(py::str(r.reason)) : py::object(py::none());
      })
      .def_readonly("eval_s", &auv::DriverResult::eval_s);
}
