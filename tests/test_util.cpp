// tests/test_util.cpp - the independent truth and the random problems of test_util.hpp, compiled
// once into etopt_test_support (the dense Eigen decompositions cost seconds of compile time
// in every translation unit that would otherwise instantiate them).
#include "test_util.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

namespace etopt_test {

Eigen::VectorXd dense_kkt(const std::vector<double>& a, const std::vector<double>& b,
                          const Eigen::MatrixXd& C, const Eigen::VectorXd& d, double scale) {
  const Index n = static_cast<Index>(a.size()), m = C.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  Eigen::VectorXd rhs(n + m);
  for (Index i = 0; i < n; ++i) {
    K(i, i) = 2.0 * scale * a[static_cast<std::size_t>(i)];
    rhs[i] = -scale * b[static_cast<std::size_t>(i)];
  }
  K.topRightCorner(n, m) = C.transpose();
  K.bottomLeftCorner(m, n) = C;
  rhs.tail(m) = d;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
  return cod.solve(rhs).head(n);
}

double slowest_rate(const std::vector<double>& curvature, const Eigen::MatrixXd& C,
                    bool augmented) {
  const Index n = C.cols(), m = C.rows();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gram(C * C.transpose());
  const Eigen::MatrixXd Cn = C / std::sqrt(gram.eigenvalues().maxCoeff());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + m, n + m);
  for (Index i = 0; i < n; ++i)
    J(i, i) = -curvature[static_cast<std::size_t>(i)];
  if (augmented) J.topLeftCorner(n, n) -= Cn.transpose() * Cn;
  J.topRightCorner(n, m) = -Cn.transpose();
  J.bottomLeftCorner(m, n) = Cn;
  return eigenvalues(J).real().cwiseAbs().minCoeff();
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& M) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
}

RandomInstance random_instance(std::uint64_t seed, const RandomOptions& o) {
  for (std::uint64_t attempt = 0;; ++attempt) {
    std::mt19937_64 rng(seed * 1000003ULL + attempt);
    RandomInstance r;
    r.seed = seed;
    r.n = uniform_int(rng, o.n_lo, o.n_hi);
    const Index n = r.n;
    r.m = uniform_int(rng, 1, std::max(1, static_cast<int>(n) / 2));
    r.graph = etopt::Graph(n);
    std::vector<Index> perm(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i)
      perm[static_cast<std::size_t>(i)] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    for (Index k = 1; k < n; ++k)
      r.graph.add_edge(
          perm[static_cast<std::size_t>(k)],
          perm[static_cast<std::size_t>(uniform_int(rng, 0, static_cast<int>(k) - 1))]);
    for (Index e = 0; e < n / 3; ++e) {
      const Index i = uniform_int(rng, 0, static_cast<int>(n) - 1);
      const Index j = uniform_int(rng, 0, static_cast<int>(n) - 1);
      if (i != j) r.graph.add_edge(i, j);
    }
    r.C = Eigen::MatrixXd::Zero(r.m, n);
    for (Index l = 0; l < r.m; ++l) {
      const int size = uniform_int(rng, std::min<int>(o.row_lo, static_cast<int>(n)),
                                   std::min<int>(o.row_hi, static_cast<int>(n)));
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int k = 0; k < size; ++k) {
        const double c = uniform(rng, 0.5, 1.5) * (uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0);
        r.C(l, perm[static_cast<std::size_t>(k)]) = c;
      }
      for (int j = 0; j < size; ++j)
        for (int k = j + 1; k < size; ++k)
          r.graph.add_edge(perm[static_cast<std::size_t>(j)], perm[static_cast<std::size_t>(k)]);
    }
    Eigen::VectorXd feasible(n);
    for (Index i = 0; i < n; ++i)
      feasible[i] = uniform(rng, -1.0, 1.0);
    r.d = r.C * feasible;
    for (Index i = 0; i < n; ++i) {
      r.a.push_back(0.5 * uniform(rng, o.curvature_lo, o.curvature_hi));
      r.b.push_back(uniform(rng, -1.0, 1.0));
    }
    r.x0 = Eigen::VectorXd(n);
    for (Index i = 0; i < n; ++i)
      r.x0[i] = uniform(rng, -1.0, 1.0);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(r.C);
    if (lu.rank() < r.m) continue;
    r.rate = slowest_rate(r.curvature(), r.C, true);
    if (!(r.rate > 0.0) || 25.0 / r.rate > o.max_t_end) continue;
    r.x_star = dense_kkt(r.a, r.b, r.C, r.d);
    return r;
  }
}

}  // namespace etopt_test
