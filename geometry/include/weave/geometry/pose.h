// Poses, rotations and the conventions weave uses everywhere.
//
// Units: meters and radians. A pose is an Eigen::Isometry3d named after Drake's monogram
// notation: X_AB is the pose of frame B measured in frame A, so p_A = X_AB * p_B and
// X_AC = X_AB * X_BC. W is the world, O an object, L a robot link, G a grasp (tool) frame.
//
// Roll-pitch-yaw follows URDF: R = Rz(yaw) * Ry(pitch) * Rx(roll) (extrinsic x, y, z).
//
//   using namespace weave::geometry;
//   Isometry3d X_WO = poseFromXyzRpy({1.0, 0.5, 0.0}, {0.0, 0.0, M_PI / 2});
//   Isometry3d X_WG = X_WO * X_OG;
//   Eigen::Vector3d rpy = rpyFromRotation(X_WO.linear());
#pragma once

#include <Eigen/Geometry>

namespace weave::geometry {

using Eigen::Isometry3d;
using Eigen::Quaterniond;
using Eigen::Vector2d;
using Eigen::Vector3d;

// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotationFromRpy(const Vector3d& rpy_rad);
// Inverse of rotationFromRpy; pitch in [-pi/2, pi/2].
Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

Isometry3d poseFromXyzRpy(const Vector3d& xyz_m, const Vector3d& rpy_rad);
// Quaternion in (w, x, y, z) order; normalized here.
Isometry3d poseFromXyzQuat(const Vector3d& xyz_m, const Quaterniond& q);
// A pose of a planar base: translation (x, y, 0) and rotation theta about z.
Isometry3d poseFromPlanar(double x_m, double y_m, double theta_rad);

// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

}  // namespace weave::geometry
