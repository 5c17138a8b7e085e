// Native peer for benchmarks/bench.py: Pinocchio's algorithms called in a C++ loop
// over random states, no Python inside the loop.
//
// Built as a shared library (benchmarks/native_peer.py) and called through ctypes, so
// that the runner times the native loops in the same process and the same interleaved
// rounds as ours and the other peers. C API:
//   pn_load(urdf, freeflyer, B, seed) -> handle (nullptr on failure, see pn_error)
//   pn_count(), pn_name(k)             the algorithms
//   pn_run(handle, k, n) -> checksum   algorithm k on states 0 .. n-1
//   pn_nq(handle), pn_nv(handle), pn_free(handle)
// States: q from pinocchio::randomConfiguration within the joint limits clipped to
// [-pi, pi] (the floating base's translation to [-1, 1]); v, a, tau ~ N(0, 1).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/joint-configuration.hpp"
#include "pinocchio/algorithm/rnea-derivatives.hpp"
#include "pinocchio/algorithm/rnea.hpp"
#include "pinocchio/multibody.hpp"
#include "pinocchio/parsers/urdf.hpp"

namespace pin = pinocchio;

namespace {

struct Bench {
  pin::Model model;
  pin::Data data;
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

void draw_states(Bench &b, int B, unsigned seed, bool freeflyer) {
  Eigen::VectorXd lo = b.model.lowerPositionLimit.cwiseMax(-M_PI);
  Eigen::VectorXd hi = b.model.upperPositionLimit.cwiseMin(M_PI);
  if (freeflyer) {
    lo.head<3>().setConstant(-1.0);
    hi.head<3>().setConstant(1.0);
  }
  std::srand(seed);  // randomConfiguration draws from std::rand
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto randn = [&](int n) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = normal(gen);
    return x;
  };
  for (int i = 0; i < B; ++i) {
    b.q.push_back(pin::randomConfiguration(b.model, lo, hi));
    b.v.push_back(randn(b.model.nv));
    b.a.push_back(randn(b.model.nv));
    b.tau.push_back(randn(b.model.nv));
  }
}

// The full symmetric D from crba's upper triangle (what the Python binding returns,
// and what ours returns).
double mirror(Bench &b) {
  b.data.M.triangularView<Eigen::StrictlyLower>() =
      b.data.M.transpose().triangularView<Eigen::StrictlyLower>();
  return b.data.M(b.model.nv - 1, 0);
}

struct Algo {
  const char *name;
  double (*call)(Bench &, int);
};

// Each returns one entry of its result, summed into a checksum so nothing is dropped.
const Algo ALGOS[] = {
    // Convention::LOCAL is crba's default (C++ and Python); crba fills the upper triangle.
    {"crba_upper", [](Bench &b, int i) { return pin::crba(b.model, b.data, b.q[i])(0, b.model.nv - 1); }},
    {"crba", [](Bench &b, int i) { pin::crba(b.model, b.data, b.q[i]); return mirror(b); }},
    {"crba_world",
     [](Bench &b, int i) {
       pin::crba(b.model, b.data, b.q[i], pin::Convention::WORLD);
       return mirror(b);
     }},
    {"nonLinearEffects",
     [](Bench &b, int i) { return pin::nonLinearEffects(b.model, b.data, b.q[i], b.v[i])[0]; }},
    {"rnea", [](Bench &b, int i) { return pin::rnea(b.model, b.data, b.q[i], b.v[i], b.a[i])[0]; }},
    {"aba", [](Bench &b, int i) { return pin::aba(b.model, b.data, b.q[i], b.v[i], b.tau[i])[0]; }},
    {"computeJointJacobians",
     [](Bench &b, int i) { return pin::computeJointJacobians(b.model, b.data, b.q[i])(0, 0); }},
    {"computeCoriolisMatrix",
     [](Bench &b, int i) {
       return pin::computeCoriolisMatrix(b.model, b.data, b.q[i], b.v[i])(0, 0);
     }},
    {"computeRNEADerivatives",
     [](Bench &b, int i) {
       pin::computeRNEADerivatives(b.model, b.data, b.q[i], b.v[i], b.a[i]);
       return b.data.dtau_dq(0, 0) + b.data.dtau_dv(0, 0);
     }},
};
constexpr int N_ALGOS = sizeof(ALGOS) / sizeof(ALGOS[0]);

std::string last_error;

}  // namespace

extern "C" {

void *pn_load(const char *urdf, int freeflyer, int B, unsigned seed) {
  try {
    auto *b = new Bench();
    if (freeflyer)
      pin::urdf::buildModel(std::string(urdf), pin::JointModelFreeFlyer(), b->model);
    else
      pin::urdf::buildModel(std::string(urdf), b->model);
    b->data = pin::Data(b->model);
    draw_states(*b, B, seed, freeflyer != 0);
    return b;
  } catch (const std::exception &e) {
    last_error = e.what();
    return nullptr;
  }
}

const char *pn_error() { return last_error.c_str(); }
int pn_count() { return N_ALGOS; }
const char *pn_name(int k) { return k >= 0 && k < N_ALGOS ? ALGOS[k].name : ""; }
int pn_nq(void *h) { return static_cast<Bench *>(h)->model.nq; }
int pn_nv(void *h) { return static_cast<Bench *>(h)->model.nv; }

double pn_run(void *h, int k, int n) {
  Bench &b = *static_cast<Bench *>(h);
  const int m = std::min<int>(n, static_cast<int>(b.q.size()));
  double sink = 0.0;
  for (int i = 0; i < m; ++i) sink += ALGOS[k].call(b, i);
  return sink;
}

void pn_free(void *h) { delete static_cast<Bench *>(h); }

}  // extern "C"
