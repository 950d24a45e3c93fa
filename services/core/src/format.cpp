#include "hil/core/format.hpp"

#include <sstream>

namespace hil::core {

std::string num(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

std::string vec(const Eigen::MatrixXd& v) {
  std::ostringstream o;
  o.precision(10);
  o << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v(i);
  o << "]";
  return o.str();
}

}  // namespace hil::core
