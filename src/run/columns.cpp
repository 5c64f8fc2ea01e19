// The time-series columns, declared once, here, for the writer and the row builder alike.
#include <functional>

#include "pardem/box/strain_path.hpp"
#include "pardem/run/outputs.hpp"

namespace pardem {

namespace {

using Emit = std::function<void(const RowData&, std::vector<double>&)>;

void put(std::vector<double>& o, const Vec3& v) { o.insert(o.end(), {v[0], v[1], v[2]}); }
void put(std::vector<double>& o, const Mat3& m) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) o.push_back(m(a, b));
}

// Every time-series column: name, width, integer?, description, and how to fill it.
const std::vector<std::pair<io::Column, Emit>>& row_spec() {
  using C = io::Column;
  static const std::vector<std::pair<io::Column, Emit>> spec = {
      {C{"step", 1, true, "time step number"}, [](auto& r, auto& o) { o.push_back(double(r.step)); }},
      {C{"t", 1, false, "time"}, [](auto& r, auto& o) { o.push_back(r.t); }},
      {C{"phase", 1, true, "index of the phase in the job"}, [](auto& r, auto& o) { o.push_back(r.phase); }},
      {C{"tau", 1, false, "t / period in deform phases, NaN elsewhere"}, [](auto& r, auto& o) { o.push_back(r.tau); }},
      {C{"box", 3, false, "box lengths Lx, Ly, Lz"}, [](auto& r, auto& o) { put(o, r.L); }},
      {C{"strain", 3, false, "engineering strain 1 - L/L0 per axis (compression positive)"},
       [](auto& r, auto& o) { put(o, engineering_strain(r.L, r.L0)); }},
      {C{"strain_true", 3, false, "true strain ln(L0/L) per axis"},
       [](auto& r, auto& o) { put(o, true_strain(r.L, r.L0)); }},
      {C{"strain_dev", 1, false, "deviatoric engineering strain sqrt(sum (e_i-e_j)^2 / 2)"},
       [](auto& r, auto& o) { o.push_back(deviatoric_strain(engineering_strain(r.L, r.L0))); }},
      {C{"strain_dev_true", 1, false, "deviatoric true strain"},
       [](auto& r, auto& o) { o.push_back(deviatoric_strain(true_strain(r.L, r.L0))); }},
      {C{"strain_rate", 3, false, "strain rate per axis, -dL/dt / L"}, [](auto& r, auto& o) { put(o, r.rate); }},
      {C{"volume_fraction", 1, false, "solid volume / box volume"},
       [](auto& r, auto& o) { o.push_back(r.g->volume_fraction); }},
      {C{"stress", 9, false, "stress tensor (contact + kinetic), compression positive"},
       [](auto& r, auto& o) { put(o, r.g->stress); }},
      {C{"stress_kinetic", 9, false, "kinetic part sum m v v / V"},
       [](auto& r, auto& o) { put(o, r.g->stress_kinetic); }},
      {C{"pressure", 1, false, "p = tr(sigma)/3"}, [](auto& r, auto& o) { o.push_back(r.g->pressure); }},
      {C{"stress_dev", 1, false, "sigma_dev = sqrt(3 J2)"}, [](auto& r, auto& o) { o.push_back(r.g->stress_dev); }},
      {C{"s_dev", 1, false, "S_dev = sigma_dev / p"}, [](auto& r, auto& o) { o.push_back(r.g->s_dev); }},
      {C{"s_dev_signed", 1, false, "S_dev with the sign of sigma_zz - (sigma_xx + sigma_yy)/2"},
       [](auto& r, auto& o) { o.push_back(r.g->s_dev_signed); }},
      {C{"fabric", 9, false, "fabric tensor (1/V) sum_p V_p sum_c n n"}, [](auto& r, auto& o) { put(o, r.g->fabric); }},
      {C{"f_dev", 1, false, "F_dev = sqrt(3 J2) of the fabric"}, [](auto& r, auto& o) { o.push_back(r.g->f_dev); }},
      {C{"f_dev_signed", 1, false, "F_dev with the sign of F_zz - (F_xx + F_yy)/2"},
       [](auto& r, auto& o) { o.push_back(r.g->f_dev_signed); }},
      {C{"contacts", 1, true, "number of contacts"}, [](auto& r, auto& o) { o.push_back(double(r.g->contacts)); }},
      {C{"rattlers", 1, true, "particles with fewer than 4 (mu = 0) or 2 (mu > 0) contacts"},
       [](auto& r, auto& o) { o.push_back(double(r.g->rattlers)); }},
      {C{"coordination", 1, false, "C = 2 contacts / particles"},
       [](auto& r, auto& o) { o.push_back(r.g->coordination); }},
      {C{"coordination_nonrattler", 1, false, "mean contacts of the non-rattlers"},
       [](auto& r, auto& o) { o.push_back(r.g->coordination_nonrattler); }},
      {C{"e_kin", 1, false, "translational kinetic energy"}, [](auto& r, auto& o) { o.push_back(r.g->e_kin); }},
      {C{"e_kin_rot", 1, false, "rotational kinetic energy"}, [](auto& r, auto& o) { o.push_back(r.g->e_kin_rot); }},
      {C{"e_elastic", 1, false, "elastic energy, normal springs"},
       [](auto& r, auto& o) { o.push_back(r.g->e_el_normal); }},
      {C{"e_elastic_t", 1, false, "elastic energy, tangential springs"},
       [](auto& r, auto& o) { o.push_back(r.g->e_el_tangential); }},
      {C{"mean_fn", 1, false, "mean normal contact force"}, [](auto& r, auto& o) { o.push_back(r.g->mean_fn); }},
      {C{"unbalanced_force", 1, false, "<|sum of contact forces on p|> / <f_n>"},
       [](auto& r, auto& o) { o.push_back(r.g->mean_unbalanced); }},
      {C{"inertial_number", 1, false, "max rate * <d> * sqrt(rho / p)"},
       [](auto& r, auto& o) { o.push_back(r.g->inertial_number); }},
      {C{"phi_wsl", 1, false, "fraction of contacts weak (f_n < <f_n>) and sliding"},
       [](auto& r, auto& o) { o.push_back(r.g->frac_wsl); }},
      {C{"phi_ssl", 1, false, "fraction strong and sliding"}, [](auto& r, auto& o) { o.push_back(r.g->frac_ssl); }},
      {C{"phi_wst", 1, false, "fraction weak and sticking"}, [](auto& r, auto& o) { o.push_back(r.g->frac_wst); }},
      {C{"phi_sst", 1, false, "fraction strong and sticking"}, [](auto& r, auto& o) { o.push_back(r.g->frac_sst); }},
      {C{"max_overlap", 1, false, "largest overlap / smaller radius"},
       [](auto& r, auto& o) { o.push_back(r.g->max_overlap_ratio); }},
      // Stress control (docs/physics.md, "Stress control"); strain-controlled rows: 0 and NaN.
      {C{"control", 3, true, "per axis: 1 = the stress servo moves it, 0 = a prescribed strain (or a fixed box)"},
       [](auto& r, auto& o) {
         for (int a = 0; a < 3; ++a) o.push_back(r.control->stress[a] ? 1.0 : 0.0);
       }},
      {C{"stress_target", 3, false, "the servo's target sigma_aa on its axes (NaN elsewhere)"},
       [](auto& r, auto& o) { put(o, r.control->target); }},
      {C{"stress_servo", 3, false, "the contact stress sigma_aa of the servo's last reading (NaN outside servo phases)"},
       [](auto& r, auto& o) { put(o, r.control->measured); }},
      {C{"q", 1, false, "sigma_zz - (sigma_xx + sigma_yy) / 2"},
       [](auto& r, auto& o) { o.push_back(r.g->stress(2, 2) - 0.5 * (r.g->stress(0, 0) + r.g->stress(1, 1))); }},
      {C{"q_over_p", 1, false, "q / p"},
       [](auto& r, auto& o) {
         o.push_back((r.g->stress(2, 2) - 0.5 * (r.g->stress(0, 0) + r.g->stress(1, 1))) / r.g->pressure);
       }},
      {C{"strain_vol", 1, false, "volumetric strain 1 - V/V0 (compression positive; V0 of the strain reference)"},
       [](auto& r, auto& o) { o.push_back(1.0 - r.L.prod() / r.L0.prod()); }},
  };
  return spec;
}

}  // namespace

std::vector<io::Column> timeseries_columns() {
  std::vector<io::Column> c;
  for (const auto& [col, emit] : row_spec()) c.push_back(col);
  return c;
}

std::vector<double> timeseries_row(const RowData& r) {
  std::vector<double> values;
  for (const auto& [col, emit] : row_spec()) emit(r, values);
  return values;
}

}  // namespace pardem
