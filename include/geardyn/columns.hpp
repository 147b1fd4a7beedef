// geardyn — the names of a response's element and rotor columns: the one place they are spelled.
//
// A column is PREFIX + NAME + SUFFIX, NAME a rotor's or element's name from the model file:
// theta_motor_rad, omega_motor_rad_s, mesh_deflection_main_m, mesh_force_main_N,
// shaft_torque_I_Nm, ground_torque_mount_Nm (write_csv, response.hpp, writes them in this order).
// FRF outputs drop the unit suffix (mesh_force_main: a load per unit torque, frf.hpp).
#pragma once

#include <string>

namespace geardyn {

/// One quantity of the response columns: name prefix, unit suffix of the CSV name, unit.
struct ColumnKind {
  const char* prefix;
  const char* suffix;
  const char* unit;
};

inline constexpr ColumnKind kThetaColumn{"theta_", "_rad", "rad"};
inline constexpr ColumnKind kOmegaColumn{"omega_", "_rad_s", "rad/s"};
inline constexpr ColumnKind kMeshDeflectionColumn{"mesh_deflection_", "_m", "m"};
inline constexpr ColumnKind kMeshForceColumn{"mesh_force_", "_N", "N"};
inline constexpr ColumnKind kShaftTorqueColumn{"shaft_torque_", "_Nm", "N*m"};
inline constexpr ColumnKind kGroundTorqueColumn{"ground_torque_", "_Nm", "N*m"};

/// PREFIX + name + SUFFIX, e.g. column_name(kMeshForceColumn, "main") = "mesh_force_main_N".
inline std::string column_name(const ColumnKind& k, const std::string& name) { return k.prefix + name + k.suffix; }
/// PREFIX + name, without the unit suffix (FRF outputs), e.g. "mesh_force_main".
inline std::string output_name(const ColumnKind& k, const std::string& name) { return k.prefix + name; }

}  // namespace geardyn
