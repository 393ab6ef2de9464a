#include "weave/geometry/pose.h"

#include <algorithm>
#include <cmath>

namespace weave::geometry {

Eigen::Matrix3d rotationFromRpy(const Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin(p).
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    // Gimbal lock: only roll - yaw (or roll + yaw) is defined; put it all in yaw.
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {roll, pitch, yaw};
}

Isometry3d poseFromXyzRpy(const Vector3d& xyz_m, const Vector3d& rpy_rad) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = rotationFromRpy(rpy_rad);
  X.translation() = xyz_m;
  return X;
}

Isometry3d poseFromXyzQuat(const Vector3d& xyz_m, const Quaterniond& q) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = xyz_m;
  return X;
}

Isometry3d poseFromPlanar(double x_m, double y_m, double theta_rad) {
  return poseFromXyzRpy({x_m, y_m, 0.0}, {0.0, 0.0, theta_rad});
}

double wrapAngle(double angle_rad) {
  double a = std::fmod(angle_rad + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

}  // namespace weave::geometry
