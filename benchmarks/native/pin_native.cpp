// Native peer for benchmarks/bench.py: Pinocchio's algorithms called in a C++ loop
// over B random states, no Python in the timed region.
//
// Usage: pin_native URDF B REPEATS SEED [freeflyer|fixed [ALGO,ALGO,...]]
//
// Output (tab separated, parsed by benchmarks/native_peer.py):
//   model   <nq> <nv> <njoints>
//   result  <algorithm> <median µs per state> <min µs per state> <B> <repeats>
//   checksum <sum of one entry of every output, so nothing is optimised away>
//
// Each repeat is one round over all algorithms (interleaved, so a burst of load from
// other processes hits every algorithm alike); the median over rounds is reported.
// States: q from pinocchio::randomConfiguration within the joint limits clipped to
// [-pi, pi] (the floating base's translation to [-1, 1]); v, a, tau ~ N(0, 1).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <utility>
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
using Clock = std::chrono::steady_clock;

namespace {

struct States {
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

States draw_states(const pin::Model &model, int B, unsigned seed, bool freeflyer) {
  Eigen::VectorXd lo = model.lowerPositionLimit.cwiseMax(-M_PI);
  Eigen::VectorXd hi = model.upperPositionLimit.cwiseMin(M_PI);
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
  States s;
  for (int i = 0; i < B; ++i) {
    s.q.push_back(pin::randomConfiguration(model, lo, hi));
    s.v.push_back(randn(model.nv));
    s.a.push_back(randn(model.nv));
    s.tau.push_back(randn(model.nv));
  }
  return s;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s URDF B REPEATS SEED [freeflyer|fixed [ALGOS]]\n", argv[0]);
    return 2;
  }
  const std::string urdf = argv[1];
  const int B = std::atoi(argv[2]);
  const int repeats = std::atoi(argv[3]);
  const unsigned seed = static_cast<unsigned>(std::atoi(argv[4]));
  const bool freeflyer = argc > 5 && std::string(argv[5]) == "freeflyer";
  // Optional comma-separated subset of the algorithms (default: all).
  const std::string only = argc > 6 ? "," + std::string(argv[6]) + "," : "";

  pin::Model model;
  if (freeflyer)
    pin::urdf::buildModel(urdf, pin::JointModelFreeFlyer(), model);
  else
    pin::urdf::buildModel(urdf, model);
  pin::Data data(model);
  const States s = draw_states(model, B, seed, freeflyer);
  double sink = 0.0;

  // Each entry: name, one call on state i (its result read into the sink).
  std::vector<std::pair<std::string, std::function<void(int)>>> algos = {
      // Convention::LOCAL is crba's default (C++ and Python); it fills the upper triangle.
      {"crba_upper", [&](int i) { sink += pin::crba(model, data, s.q[i])(0, model.nv - 1); }},
      // The full symmetric D (what the Python binding returns, and what ours returns).
      {"crba",
       [&](int i) {
         pin::crba(model, data, s.q[i]);
         data.M.triangularView<Eigen::StrictlyLower>() =
             data.M.transpose().triangularView<Eigen::StrictlyLower>();
         sink += data.M(model.nv - 1, 0);
       }},
      {"crba_world",
       [&](int i) {
         pin::crba(model, data, s.q[i], pin::Convention::WORLD);
         data.M.triangularView<Eigen::StrictlyLower>() =
             data.M.transpose().triangularView<Eigen::StrictlyLower>();
         sink += data.M(model.nv - 1, 0);
       }},
      {"nonLinearEffects",
       [&](int i) { sink += pin::nonLinearEffects(model, data, s.q[i], s.v[i])[0]; }},
      {"rnea", [&](int i) { sink += pin::rnea(model, data, s.q[i], s.v[i], s.a[i])[0]; }},
      {"aba", [&](int i) { sink += pin::aba(model, data, s.q[i], s.v[i], s.tau[i])[0]; }},
      {"computeJointJacobians",
       [&](int i) { sink += pin::computeJointJacobians(model, data, s.q[i])(0, 0); }},
      {"computeCoriolisMatrix",
       [&](int i) { sink += pin::computeCoriolisMatrix(model, data, s.q[i], s.v[i])(0, 0); }},
      {"computeRNEADerivatives",
       [&](int i) {
         pin::computeRNEADerivatives(model, data, s.q[i], s.v[i], s.a[i]);
         sink += data.dtau_dq(0, 0) + data.dtau_dv(0, 0);
       }},
  };

  if (!only.empty()) {
    std::vector<std::pair<std::string, std::function<void(int)>>> kept;
    for (auto &a : algos)
      if (only.find("," + a.first + ",") != std::string::npos) kept.push_back(a);
    algos.swap(kept);
  }
  std::vector<std::vector<double>> samples(algos.size());
  for (auto &a : algos)  // warm-up: first touches of data's buffers
    for (int i = 0; i < std::min(B, 100); ++i) a.second(i);
  for (int r = 0; r < repeats; ++r) {
    for (size_t k = 0; k < algos.size(); ++k) {
      const auto t0 = Clock::now();
      for (int i = 0; i < B; ++i) algos[k].second(i);
      const std::chrono::duration<double, std::micro> dt = Clock::now() - t0;
      samples[k].push_back(dt.count() / B);
    }
  }
  std::printf("model\t%d\t%d\t%d\n", model.nq, model.nv, model.njoints);
  for (size_t k = 0; k < algos.size(); ++k) {
    std::printf("result\t%s\t%.6f\t%.6f\t%d\t%d\n", algos[k].first.c_str(), median(samples[k]),
                *std::min_element(samples[k].begin(), samples[k].end()), B, repeats);
  }
  std::printf("checksum\t%.17g\n", sink);
  return 0;
}
