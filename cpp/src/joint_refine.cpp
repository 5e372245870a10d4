// Joint variable-projection refinement of a cluster of targets; see dsrsic/detail/joint_refine.hpp.
#include "dsrsic/detail/joint_refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Cholesky>

#include "dsrsic/detail/atom_kernel.hpp"
#include "dsrsic/detail/lm_driver.hpp"
#include "dsrsic/detail/stages.hpp"

namespace dsrsic::detail {

namespace {

using cd = std::complex<double>;

struct Moments {
  cd m[3][5];
};

// J(U) and the moments it and its Gauss-Newton system are made of, at one point U of the cluster.
struct Evaluation {
  std::vector<Moments> mu;    // per member p: mu_p[i][l] = sum m^i t^l exp(+i psi(u_p)) Y
  std::vector<Moments> nu;    // per pair p < q (row-major upper triangle): moments of ones at u_p - u_q
  Eigen::MatrixXcd gram;      // G = A^H A
  Eigen::VectorXcd c, alpha;  // c = A^H Y, alpha = G^{-1} c
  double cost = 0.0;          // J = Re(c^H alpha) = ||Y||^2 - ||Y - A alpha||^2
  bool ok = false;            // false: G not positive definite (coincident atoms)
};

int pair_index(int n, int p, int q) { return p * n - p * (p + 1) / 2 + (q - p - 1); }  // p < q

class Cluster {
 public:
  Cluster(const Plan& plan, const CMatrix& y, int n)
      : plan_(plan), y_(y), n_(n), ones_(CMatrix::Ones(plan.n_sensors, plan.n_work)) {
    atom_moments(plan, ones_, Params{}, self_.m);  // nu_pp = sum m^i t^l
  }

  Evaluation evaluate(const std::vector<Params>& u) const {
    Evaluation ev;
    ev.mu.resize(n_);
    ev.nu.resize(static_cast<std::size_t>(n_) * (n_ - 1) / 2);
    for (int p = 0; p < n_; ++p) atom_moments(plan_, y_, u[p], ev.mu[p].m);
    for (int p = 0; p < n_; ++p)
      for (int q = p + 1; q < n_; ++q) {
        Params du;
        for (int k = 0; k < 4; ++k) du[k] = u[p][k] - u[q][k];
        atom_moments(plan_, ones_, du, ev.nu[pair_index(n_, p, q)].m);
      }
    const double norm = static_cast<double>(plan_.n_sensors) * plan_.n_work;
    ev.gram.resize(n_, n_);
    ev.c.resize(n_);
    for (int p = 0; p < n_; ++p) {
      ev.c(p) = ev.mu[p].m[0][0];
      for (int q = 0; q < n_; ++q) ev.gram(p, q) = p == q ? cd(norm) : nu(ev, p, q, 0, 0);
    }
    Eigen::LLT<Eigen::MatrixXcd> llt(ev.gram);
    if (llt.info() != Eigen::Success) return ev;
    ev.alpha = llt.solve(ev.c);
    ev.cost = ev.c.dot(ev.alpha).real();  // c^H G^{-1} c
    ev.ok = std::isfinite(ev.cost);
    return ev;
  }

  // nu_pq[m^i t^l] = sum m^i t^l exp(+i psi(u_p - u_q)); nu_qp = conj(nu_pq) (the moments are real-weighted).
  cd nu(const Evaluation& ev, int p, int q, int i, int l) const {
    if (p == q) return self_.m[i][l];
    if (p < q) return ev.nu[pair_index(n_, p, q)].m[i][l];
    return std::conj(ev.nu[pair_index(n_, q, p)].m[i][l]);
  }

  // Gauss-Newton normal matrix N and gradient of J (header equations), size 4n.
  void normal_equations(const Evaluation& ev, Eigen::MatrixXd& nmat, Eigen::VectorXd& grad) const {
    const int nt = 4 * n_;
    const cd I(0.0, 1.0);
    double kappa[4];
    for (int k = 0; k < 4; ++k) {
      const PhaseBasis& b = kPhaseBasis[k];
      kappa[k] = plan_.k0 * std::pow(plan_.ula.spacing, b.dexp) * b.f;
    }
    Eigen::MatrixXcd jtj(nt, nt), b_mat(n_, nt);  // J_U^H J_U and A^H J_U
    grad.resize(nt);
    for (int p = 0; p < n_; ++p)
      for (int k = 0; k < 4; ++k) {
        const PhaseBasis& bk = kPhaseBasis[k];
        const int col = 4 * p + k;
        cd jr = ev.mu[p].m[bk.i][bk.l];
        for (int q = 0; q < n_; ++q) {
          jr -= ev.alpha(q) * nu(ev, p, q, bk.i, bk.l);
          b_mat(q, col) = -I * ev.alpha(p) * kappa[k] * nu(ev, q, p, bk.i, bk.l);
          for (int l = 0; l < 4; ++l) {
            const PhaseBasis& bl = kPhaseBasis[l];
            jtj(col, 4 * q + l) = std::conj(ev.alpha(p)) * ev.alpha(q) * (kappa[k] * kappa[l]) *
                                  nu(ev, p, q, bk.i + bl.i, bk.l + bl.l);
          }
        }
        grad(col) = 2.0 * (I * std::conj(ev.alpha(p)) * kappa[k] * jr).real();
      }
    Eigen::LLT<Eigen::MatrixXcd> llt(ev.gram);
    const Eigen::MatrixXcd proj = b_mat.adjoint() * llt.solve(b_mat);
    nmat = 2.0 * (jtj - proj).real();
    nmat = 0.5 * (nmat + nmat.transpose()).eval();  // exact symmetry for the Cholesky of the damped system
  }

 private:
  const Plan& plan_;
  const CMatrix& y_;
  int n_;
  CMatrix ones_;
  Moments self_;
};

// The joint cost J(U) for the LM driver: U flat as x = (u_1 .. u_n), coordinate k of target p at 4 p + k;
// N is the Gauss-Newton matrix of the projected residual, built at the current point only, and the width
// weight of target p's coordinates is |alpha_p|^2 M K' (the single-target J of that target).
class JointCost final : public LmProblem {
 public:
  JointCost(const Cluster& cluster, int n, double norm) : cluster_(cluster), n_(n), norm_(norm) {}

  bool evaluate(const Eigen::VectorXd& x, double& cost) override {
    trial_ = cluster_.evaluate(to_params(x));
    cost = trial_.cost;
    return trial_.ok;
  }
  void accept() override { current_ = std::move(trial_); }
  void linearize(Eigen::VectorXd& grad, Eigen::MatrixXd& normal, Eigen::VectorXd& weight) override {
    cluster_.normal_equations(current_, normal, grad);
    weight.resize(4 * n_);
    for (int i = 0; i < 4 * n_; ++i) weight(i) = std::norm(current_.alpha(i / 4)) * norm_;
  }
  const Evaluation& current() const { return current_; }

  std::vector<Params> to_params(const Eigen::VectorXd& x) const {
    std::vector<Params> u(n_);
    for (int p = 0; p < n_; ++p)
      for (int k = 0; k < 4; ++k) u[p][k] = x(4 * p + k);
    return u;
  }

 private:
  const Cluster& cluster_;
  int n_;
  double norm_;
  Evaluation current_, trial_;
};

}  // namespace


std::vector<std::vector<int>> joint_clusters(const Plan& plan, const std::vector<Params>& params) {
  const int n = static_cast<int>(params.size());
  std::vector<std::vector<int>> out;
  if (n < 2 || plan.options.joint_refine == JointRefine::Off) return out;
  if (plan.options.joint_refine == JointRefine::On) {
    out.emplace_back(n);
    std::iota(out.back().begin(), out.back().end(), 0);
    return out;
  }
  const double lambda = plan.ula.wavelength, cells = plan.options.joint_cluster_cells;
  const double t_bar = plan.time(0) + 0.5 * plan.dt * (plan.n_work - 1);
  const double s_cell = lambda / (plan.n_sensors * plan.ula.spacing);               // array cell in sin(theta)
  const double v_cell = lambda * plan.sampling.fs / plan.sampling.n_snapshots;      // Doppler cell lambda / T
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int a) {
    while (root[a] != a) a = root[a] = root[root[a]];
    return a;
  };
  for (int p = 0; p < n; ++p)
    for (int q = p + 1; q < n; ++q) {
      const double ds = (params[p][0] + params[p][1] * t_bar) - (params[q][0] + params[q][1] * t_bar);
      const double dv = (params[p][2] + params[p][3] * t_bar) - (params[q][2] + params[q][3] * t_bar);
      const bool close_s = plan.n_sensors == 1 || std::abs(ds) / s_cell < cells;
      if (close_s && std::abs(dv) / v_cell < cells) {
        const int a = find(p), b = find(q);
        root[std::max(a, b)] = std::min(a, b);
      }
    }
  std::vector<int> slot(n, -1);
  for (int p = 0; p < n; ++p) {
    const int c = find(p);
    if (slot[c] < 0) {
      slot[c] = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[slot[c]].push_back(p);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const std::vector<int>& c) { return c.size() < 2; }),
            out.end());
  return out;
}

double joint_cost(const Plan& plan, const CMatrix& y, const std::vector<Params>& u, Eigen::VectorXd* grad,
                  Eigen::MatrixXd* normal) {
  const Cluster cluster(plan, y, static_cast<int>(u.size()));
  const Evaluation ev = cluster.evaluate(u);
  if (!ev.ok) return std::numeric_limits<double>::quiet_NaN();
  if (grad || normal) {
    Eigen::MatrixXd nmat;
    Eigen::VectorXd g;
    cluster.normal_equations(ev, nmat, g);
    if (grad) *grad = g;
    if (normal) *normal = nmat;
  }
  return ev.cost;
}

JointRefinement joint_refine(const Plan& plan, CMatrix& r, std::vector<Params>& params,
                             std::vector<std::complex<double>>& alphas, const std::vector<int>& members) {
  const int n = static_cast<int>(members.size());
  JointRefinement res;
  if (n < 2) return res;
  const CMatrix r_in = r;
  const double e_in = energy(r, plan.n_threads);
  res.residual = e_in;

  const int nt = 4 * n;
  Eigen::VectorXd x0(nt), lo(nt), hi(nt);
  for (int p = 0; p < n; ++p) {
    for (int k = 0; k < 4; ++k) {
      x0(4 * p + k) = params[members[p]][k];
      lo(4 * p + k) = plan.lower[k];
      hi(4 * p + k) = plan.upper[k];
    }
    atom_add(plan, r, params[members[p]], alphas[members[p]]);  // r <- Y (cluster added back)
  }
  const Cluster cluster(plan, r, n);
  JointCost problem(cluster, n, static_cast<double>(plan.n_sensors) * plan.n_work);
  LmSettings settings;
  settings.max_iterations = plan.options.max_joint_iterations;
  settings.step_tol = plan.options.joint_step_tol;
  settings.gauss_newton = true;
  settings.unevaluated_final_step = false;  // alpha(U) and the residual are needed at the final point
  const LmResult lm = lm_maximise(problem, x0, lo, hi, settings);
  if (lm.status == RefineStatus::NotRefined) {  // G singular at the start
    r = r_in;
    return res;
  }
  res.status = lm.status;
  res.iterations = lm.iterations;
  // r <- Y - A(U) alpha(U); keep the result only if the residual did not grow.
  const std::vector<Params> u = problem.to_params(lm.x);
  const Eigen::VectorXcd& alpha = problem.current().alpha;
  double e_out = e_in;
  for (int p = 0; p < n; ++p) e_out = atom_add(plan, r, u[p], -alpha(p));
  if (!(e_out <= e_in)) {
    r = r_in;
    res.status = RefineStatus::NotRefined;
    return res;
  }
  for (int p = 0; p < n; ++p) {
    params[members[p]] = u[p];
    alphas[members[p]] = alpha(p);
  }
  res.residual = e_out;
  return res;
}

}  // namespace dsrsic::detail
