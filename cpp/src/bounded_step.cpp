// Damped, box-constrained Newton step; see dsrsic/detail/bounded_step.hpp.
#include "dsrsic/detail/bounded_step.hpp"

#include <vector>

#include <Eigen/Cholesky>

namespace dsrsic::detail {

bool bounded_damped_step(const Eigen::MatrixXd& ns, const Eigen::VectorXd& gs, double mu,
                         const Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                         const Eigen::VectorXd& scale, Eigen::VectorXd& delta_s) {
  const int nf = static_cast<int>(gs.size());
  delta_s = Eigen::VectorXd::Zero(nf);
  std::vector<bool> pinned(nf, false);
  for (int round = 0; round <= nf; ++round) {
    std::vector<int> act;
    for (int a = 0; a < nf; ++a)
      if (!pinned[a]) act.push_back(a);
    if (act.empty()) break;
    const int na = static_cast<int>(act.size());
    Eigen::MatrixXd sys(na, na);
    Eigen::VectorXd rhs(na);
    for (int i = 0; i < na; ++i) {
      rhs(i) = gs(act[i]);
      for (int a = 0; a < nf; ++a)
        if (pinned[a]) rhs(i) -= ns(act[i], a) * delta_s(a);
      for (int j = 0; j < na; ++j) sys(i, j) = ns(act[i], act[j]) + (i == j ? mu : 0.0);
    }
    Eigen::LLT<Eigen::MatrixXd> llt(sys);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::VectorXd sol = llt.solve(rhs);
    bool violated = false;
    for (int i = 0; i < na; ++i) {
      const int a = act[i];
      delta_s(a) = sol(i);
      const double target = x(a) + delta_s(a) * scale(a);
      if (target < lo(a) || target > hi(a)) {
        delta_s(a) = ((target < lo(a) ? lo(a) : hi(a)) - x(a)) / scale(a);
        pinned[a] = true;
        violated = true;
      }
    }
    if (!violated) break;
  }
  return true;
}

}  // namespace dsrsic::detail
