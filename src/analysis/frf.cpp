// geardyn — frequency response functions (see frf.hpp).
#include "geardyn/frf.hpp"

#include <charconv>
#include <cmath>
#include <ostream>

#include "geardyn/columns.hpp"
#include "geardyn/element_loads.hpp"
#include "geardyn/error.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

using Eigen::Index;
using cd = std::complex<double>;

Eigen::VectorXcd loads_of(const Coordinates& co, const Eigen::VectorXcd& Q, double w) {
  std::vector<std::size_t> rows(co.mesh_rows);
  rows.insert(rows.end(), co.shaft_rows.begin(), co.shaft_rows.end());
  Eigen::VectorXcd out(static_cast<Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Index e = static_cast<Index>(rows[k]);
    const cd defl = co.G.row(e).cast<cd>().dot(Q);  // dot() conjugates its first argument: G is real
    // The linear law k·δ + c·δ̇ under δ = δ̂ e^{iωt} (frequency_response refuses other laws); with
    // hysteretic damping the complex stiffness k(1 + iη) instead.
    const Element& el = co.elems[rows[k]];
    const LinearPart lin = el.law->linear();
    out[static_cast<Index>(k)] =
        (co.Hhat.size() > 0 ? cd(lin.stiffness, el.loss_factor * lin.stiffness) : cd(lin.stiffness, w * lin.damping)) * defl;
  }
  return out;
}

void check_rotor(const Coordinates& co, std::size_t rotor) {
  if (rotor >= co.n) throw InputError("frf: rotor index " + std::to_string(rotor) + " out of range");
}

Eigen::VectorXcd direct_impl(const Coordinates& co, const Eigen::MatrixXd& Chat, std::size_t rotor, double w) {
  const Index n = static_cast<Index>(co.n);
  Eigen::MatrixXcd D(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      D(i, j) = cd(i == j ? co.omega2[i] - w * w : 0.0, co.Hhat.size() > 0 ? co.Hhat(i, j) : w * Chat(i, j));
  const Eigen::VectorXcd rhs = co.B.col(static_cast<Index>(rotor)).cast<cd>();
  const Eigen::VectorXcd Q = D.fullPivLu().solve(rhs);
  if (!Q.allFinite()) throw SolverError("frf: singular dynamic stiffness at omega = " + std::to_string(w) + " rad/s");
  return loads_of(co, Q, w);
}

Eigen::VectorXcd modal_impl(const Coordinates& co, const Eigen::MatrixXd& Chat, std::size_t rotor, double w) {
  const Index n = static_cast<Index>(co.n);
  Eigen::VectorXcd Q(n);
  for (Index j = 0; j < n; ++j) {
    const cd d(co.omega2[j] - w * w, co.Hhat.size() > 0 ? co.Hhat(j, j) : w * Chat(j, j));
    Q[j] = co.B(j, static_cast<Index>(rotor)) / d;
  }
  if (!Q.allFinite()) throw SolverError("frf: singular modal dynamic stiffness at omega = " + std::to_string(w) + " rad/s");
  return loads_of(co, Q, w);
}

// The unit in a CSV column name: N_per_Nm (mesh force) or Nm_per_Nm (shaft torque).
std::string frf_unit_tag(const std::string& unit) { return unit == "N/(N*m)" ? "N_per_Nm" : "Nm_per_Nm"; }

// ",v" in shortest round-trip form.
void append_csv_number(std::string& line, double v) {
  char buf[32];
  line += ',';
  line.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

}  // namespace

Eigen::VectorXcd frf_direct(const Model& /*m*/, const Coordinates& co, std::size_t rotor, double omega_rad_s) {
  check_rotor(co, rotor);
  return direct_impl(co, co.Chat, rotor, omega_rad_s);
}

Eigen::VectorXcd frf_modal(const Model& /*m*/, const Coordinates& co, std::size_t rotor, double omega_rad_s) {
  check_rotor(co, rotor);
  return modal_impl(co, co.Chat, rotor, omega_rad_s);
}

FrfResult frequency_response(const Model& m, const Coordinates& co, const FrfOptions& opt) {
  if (const Element* e = first_nonlinear_element(co))
    throw InputError("frf cannot analyse " + e->label() + ": its element law '" + e->law->name() +
                     "' is not linear (a frequency response is defined for linear laws only)");
  check_rotor(co, opt.rotor);
  if (!(std::isfinite(opt.f_min_hz) && opt.f_min_hz > 0.0))
    throw InputError("frf: f_min must be finite and > 0 Hz, got " + std::to_string(opt.f_min_hz));
  if (!(std::isfinite(opt.f_max_hz) && opt.f_max_hz > opt.f_min_hz))
    throw InputError("frf: f_max must be finite and > f_min, got " + std::to_string(opt.f_max_hz));
  if (opt.points < 2) throw InputError("frf: points must be >= 2, got " + std::to_string(opt.points));
  FrfResult r;
  r.input_rotor = m.rotors[opt.rotor].name;
  for (const Mesh& x : m.meshes) { r.outputs.push_back(output_name(kMeshForceColumn, x.name)); r.units.push_back("N/(N*m)"); }
  for (const Shaft& x : m.shafts) { r.outputs.push_back(output_name(kShaftTorqueColumn, x.name)); r.units.push_back("N*m/(N*m)"); }
  const Eigen::MatrixXd Chat = co.Chat;
  const Index np = opt.points, no = static_cast<Index>(r.outputs.size());
  r.frequency_hz.resize(np);
  r.direct.resize(np, no);
  r.modal.resize(np, no);
  const double l0 = std::log(opt.f_min_hz), l1 = std::log(opt.f_max_hz);
  for (Index i = 0; i < np; ++i) {
    const double f = i == 0 ? opt.f_min_hz : (i == np - 1 ? opt.f_max_hz : std::exp(l0 + (l1 - l0) * static_cast<double>(i) / static_cast<double>(np - 1)));
    r.frequency_hz[i] = f;
    const double w = 2.0 * kPi * f;
    r.direct.row(i) = direct_impl(co, Chat, opt.rotor, w).transpose();
    r.modal.row(i) = modal_impl(co, Chat, opt.rotor, w).transpose();
  }
  return r;
}

std::vector<FrfGridPeak> frf_grid_peaks(const FrfResult& r, const Eigen::MatrixXcd& h, Eigen::Index col) {
  std::vector<FrfGridPeak> p;
  for (Index i = 1; i + 1 < h.rows(); ++i) {
    const double a = std::abs(h(i - 1, col)), b = std::abs(h(i, col)), c = std::abs(h(i + 1, col));
    if (b > a && b >= c) p.push_back({r.frequency_hz[i], b});
  }
  return p;
}

void write_frf_csv(std::ostream& os, const FrfResult& r) {
  std::string line = "frequency_hz";
  for (std::size_t k = 0; k < r.outputs.size(); ++k)
    for (const char* method : {"direct", "modal"})
      line += ',' + r.outputs[k] + '_' + method + "_abs_" + frf_unit_tag(r.units[k]) + ',' + r.outputs[k] + '_' + method + "_phase_deg";
  os << line << '\n';
  for (Index i = 0; i < r.frequency_hz.size(); ++i) {
    line.clear();
    char buf[32];
    line.append(buf, std::to_chars(buf, buf + sizeof buf, r.frequency_hz[i]).ptr);
    for (Index k = 0; k < r.direct.cols(); ++k)
      for (const Eigen::MatrixXcd* h : {&r.direct, &r.modal}) {
        append_csv_number(line, std::abs((*h)(i, k)));
        append_csv_number(line, std::arg((*h)(i, k)) * 180.0 / kPi);
      }
    line += '\n';
    os << line;
  }
}

}  // namespace geardyn
