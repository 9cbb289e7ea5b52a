#include "pbdwood/model/particles.hpp"

namespace pbdwood {

void Particles::resize(int n) {
  rest_x.setZero(3, n);
  x.setZero(3, n);
  x_prev.setZero(3, n);
  v.setZero(3, n);
  q.assign(n, Eigen::Quaterniond::Identity());
  q_prev.assign(n, Eigen::Quaterniond::Identity());
  omega.setZero(3, n);
  mass.setZero(n);
  inv_mass.setZero(n);
  radius.setZero(n);
  inv_inertia.setZero(n);
  force.setZero(3, n);
}

}  // namespace pbdwood
