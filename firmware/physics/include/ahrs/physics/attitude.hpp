// Attitude conventions of the whole emulator, fixed here once (they match protocol/PROTOCOL.md):
//  - navigation frame: magnetic NED, x to magnetic north, y east, z down. Working in magnetic
//    north means the declination only matters for true heading (true = magnetic + declination);
//  - body axes: x forward, y right, z down;
//  - Euler angles in the aerospace z-y-x order: heading ψ about z (clockwise from north seen from
//    above, i.e. turning from north towards east is positive), then pitch θ about the new y
//    (nose up positive), then roll φ about the new x (right wing down positive);
//  - C_bn = R_x(φ)·R_y(θ)·R_z(ψ) maps a vector in NED to body axes; its rows are the body axes
//    written in NED, so the heading of body x is atan2(C[0][1], C[0][0]).
#pragma once
#include "ahrs/physics/mat3.hpp"

namespace ahrs::physics {

inline constexpr float kPi = 3.14159265358979f;
inline constexpr float kDegPerRad = 180.0f / kPi;
inline constexpr float kRadPerDeg = kPi / 180.0f;

// Radians. heading in (-π, π], pitch in [-π/2, π/2], roll in (-π, π].
struct Euler {
  float heading, pitch, roll;
};

// NED → body.
Mat3 dcm_from_euler(Euler e);
Euler euler_from_dcm(const Mat3& c_bn);

// Body angular rate (rad/s, body axes) from the Euler angles and their time derivatives.
Vec3 body_rate(Euler e, Euler rates);

// Rotation about body z by angle a (radians): body' = R_z(a)·body. A board turned clockwise on
// its mount (seen from above) by a has C_bn(board) = R_z(a)·C_bn(mount).
Mat3 rot_z(float a);

// Angle wrapped to (-π, π].
float wrap_pi(float a);
// Degrees wrapped to [0, 360).
float wrap_360(float deg);

// Tilt-compensated magnetic heading from a body-axis field b and the gravity direction g in body
// axes (what the accelerometer reads here: +z when level): level the field with the pitch and
// roll that g gives, then heading = atan2(-Y_h, X_h). Radians in (-π, π]. This is the formula the
// truth heading of a test is checked against.
float tilt_compensated_heading(Vec3 b, Vec3 g);

}  // namespace ahrs::physics
