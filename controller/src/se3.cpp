#include "mbc/controller/se3.h"

namespace mbc {

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) {
  // Through the unit quaternion, angle = 2 atan2(|q.vec|, |q.w|): accurate at
  // every angle, also near 0 and pi where acos of the trace is not.
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace mbc
