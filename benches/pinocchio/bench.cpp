// Pinocchio's RNEA and CRBA on flatarm's planar arms, for comparison with `cargo bench --bench
// dynamics` (benches/dynamics.rs) on the same machine. Built and run by run.sh.
//
//     bench PARAMS.txt [--samples N] [--sample-ms MS]
//
// PARAMS.txt is written by gen_params.py from the robot YAML files: per robot its links and two
// check states with reference results computed independently of Pinocchio (d'Alembert's principle,
// cross-checked against docs/physics.md's closed form).
//
// The model: a chain of revolute-Z joints (JointModelRZ, nq = nv = 1: q is the relative angle q_k
// of flatarm's convention), joint 1 at the base origin, joint k+1 placed at x = a_k in link k's
// frame. Link k's body is its own mass m_k at (a_Gk, 0, 0) with rotational inertia I_Gk about z
// (the same value is used about x and y; they do not enter a planar chain's joint torques), plus,
// if it has one, the counterweight m_ck as a point mass at (-a_ck, 0, 0); pinocchio::Inertia's
// operator+ combines them. Gravity is (0, -g, 0) (g = 0 for a horizontal plane, as for all the
// benchmark arms). Springs and dampers of the passive joints are not part of M, b or the RNEA.
//
// Timing, as in benches/dynamics.rs: BATCH = 64 precomputed random states (q in [-pi, pi), qd in
// [-3, 3), qdd in [-10, 10)); one sample runs the batch `reps` times (about --sample-ms, default
// 10 ms), timed with this thread's CPU time (CLOCK_THREAD_CPUTIME_ID); the fastest of --samples
// (default 50) samples, divided by reps * BATCH, is the ns per call. The samples of all kernels
// and arms are interleaved (sample s of each before sample s + 1 of any), so that a burst of load
// on the shared machine is spread over all of them. Kernels:
//   rnea        pinocchio::rnea(model, data, q, v, a)
//   rnea_a0     pinocchio::rnea(model, data, q, v, 0)   (b + g; g = 0 on the horizontal arms)
//   nle         pinocchio::nonLinearEffects(model, data, q, v)   (the same numbers)
//   crba_full   pinocchio::crba(model, data, q) and the strictly lower triangle of data.M filled
//               from the upper one (the full symmetric matrix, as flatarm's mass_matrix returns)
//   crba_upper  pinocchio::crba(model, data, q) alone (upper triangle only, Pinocchio's output)
//
// With -DBENCH_USE_LIBRARY (and -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, linking
// libpinocchio_default.so) the calls go through Eigen::Ref arguments to the explicit
// instantiations compiled into the wheel's shared library instead of being compiled from the
// headers with this file's flags.

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int BATCH = 64;
constexpr double TOLERANCE = 1e-10;

struct Link {
  double length, mass, com, inertia, cw_mass, cw_distance;
};

struct Check {
  std::string label;
  Eigen::VectorXd q, v, a, tau, bias;
  Eigen::MatrixXd M;
};

struct Robot {
  std::string name;
  int n = 0;
  double gravity = 0.0;
  std::vector<Link> links;
  std::vector<Check> checks;
};

[[noreturn]] void die(const std::string &msg) {
  std::fprintf(stderr, "bench: %s\n", msg.c_str());
  std::exit(1);
}

Eigen::VectorXd read_vector(std::istringstream &in, int len, const std::string &what) {
  Eigen::VectorXd x(len);
  for (int i = 0; i < len; ++i)
    if (!(in >> x[i])) die("short record: " + what);
  return x;
}

std::vector<Robot> read_params(const std::string &path) {
  std::ifstream f(path);
  if (!f) die("cannot open " + path);
  std::vector<Robot> robots;
  std::string line;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string tag;
    if (!(in >> tag)) continue;
    if (tag == "robot") {
      Robot r;
      if (!(in >> r.name >> r.n >> r.gravity)) die("bad robot line: " + line);
      robots.push_back(r);
      continue;
    }
    if (robots.empty()) die("record before any robot: " + line);
    Robot &r = robots.back();
    if (tag == "link") {
      Link l;
      if (!(in >> l.length >> l.mass >> l.com >> l.inertia >> l.cw_mass >> l.cw_distance))
        die("bad link line: " + line);
      r.links.push_back(l);
    } else if (tag == "check") {
      Check c;
      in >> c.label;
      r.checks.push_back(c);
    } else {
      if (r.checks.empty()) die("state before check: " + line);
      Check &c = r.checks.back();
      if (tag == "q") c.q = read_vector(in, r.n, tag);
      else if (tag == "v") c.v = read_vector(in, r.n, tag);
      else if (tag == "a") c.a = read_vector(in, r.n, tag);
      else if (tag == "tau") c.tau = read_vector(in, r.n, tag);
      else if (tag == "bias") c.bias = read_vector(in, r.n, tag);
      else if (tag == "M") {
        Eigen::VectorXd m = read_vector(in, r.n * r.n, tag);
        c.M = Eigen::Map<Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(m.data(), r.n, r.n);
      } else die("unknown record: " + tag);
    }
  }
  for (const Robot &r : robots)
    if (static_cast<int>(r.links.size()) != r.n) die(r.name + ": link count differs from n");
  return robots;
}

pinocchio::Model build_model(const Robot &r) {
  using pinocchio::Inertia;
  using pinocchio::SE3;
  pinocchio::Model model;
  pinocchio::JointIndex parent = 0;  // the universe
  double offset = 0.0;               // x of this joint in the parent link's frame
  for (int k = 0; k < r.n; ++k) {
    const Link &l = r.links[k];
    SE3 placement(Eigen::Matrix3d::Identity(), Eigen::Vector3d(offset, 0.0, 0.0));
    pinocchio::JointIndex j = model.addJoint(parent, pinocchio::JointModelRZ(), placement,
                                             "joint" + std::to_string(k + 1));
    Inertia body(l.mass, Eigen::Vector3d(l.com, 0.0, 0.0),
                 Eigen::Vector3d(l.inertia, l.inertia, l.inertia).asDiagonal());
    if (l.cw_mass != 0.0)
      body += Inertia(l.cw_mass, Eigen::Vector3d(-l.cw_distance, 0.0, 0.0),
                      Eigen::Matrix3d::Zero());
    model.appendBodyToJoint(j, body, SE3::Identity());
    parent = j;
    offset = l.length;
  }
  model.gravity.linear(Eigen::Vector3d(0.0, -r.gravity, 0.0));
  return model;
}

// The calls, through Eigen::Ref in the library build so that they resolve to the wheel's
// explicit instantiations.
#ifdef BENCH_USE_LIBRARY
using Vec = Eigen::Ref<const Eigen::VectorXd>;
#define BENCH_VEC(x) Vec(x)
#else
#define BENCH_VEC(x) (x)
#endif

inline const Eigen::VectorXd &call_rnea(const pinocchio::Model &m, pinocchio::Data &d,
                                        const Eigen::VectorXd &q, const Eigen::VectorXd &v,
                                        const Eigen::VectorXd &a) {
  return pinocchio::rnea(m, d, BENCH_VEC(q), BENCH_VEC(v), BENCH_VEC(a));
}

inline const Eigen::VectorXd &call_nle(const pinocchio::Model &m, pinocchio::Data &d,
                                       const Eigen::VectorXd &q, const Eigen::VectorXd &v) {
  return pinocchio::nonLinearEffects(m, d, BENCH_VEC(q), BENCH_VEC(v));
}

inline const Eigen::MatrixXd &call_crba(const pinocchio::Model &m, pinocchio::Data &d,
                                        const Eigen::VectorXd &q) {
  return pinocchio::crba(m, d, BENCH_VEC(q), pinocchio::Convention::LOCAL);
}

inline void fill_lower(Eigen::MatrixXd &M) {
  M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
}

// max|x - ref| / max(max|ref|, floor): relative to the reference, or to `floor` where the
// reference is (analytically) zero, as b is on a balanced 2-DOF.
double rel_err(const Eigen::MatrixXd &x, const Eigen::MatrixXd &ref, double floor = 0.0) {
  double scale = std::max(ref.cwiseAbs().maxCoeff(), floor);
  if (scale == 0.0) scale = 1.0;
  return (x - ref).cwiseAbs().maxCoeff() / scale;
}

// Checks Pinocchio against the references; returns the worst relative error.
double check(const Robot &r, const pinocchio::Model &model, pinocchio::Data &data) {
  double worst = 0.0;
  for (const Check &c : r.checks) {
    Eigen::VectorXd tau = call_rnea(model, data, c.q, c.v, c.a);
    Eigen::VectorXd bias = call_rnea(model, data, c.q, c.v, Eigen::VectorXd::Zero(r.n));
    Eigen::VectorXd nle = call_nle(model, data, c.q, c.v);
    call_crba(model, data, c.q);
    fill_lower(data.M);
    Eigen::MatrixXd M = data.M;
    // b is scaled by max(max|b|, max|tau|): the balanced 2-DOF's b is zero up to round-off.
    const double b_floor = c.tau.cwiseAbs().maxCoeff();
    double e_tau = rel_err(tau, c.tau), e_bias = rel_err(bias, c.bias, b_floor);
    double e_nle = rel_err(nle, c.bias, b_floor), e_m = rel_err(M, c.M);
    std::printf("  %-12s %-6s |tau| %.6e (ref %.6e, rel err %.1e)  |b| %.6e (rel err %.1e, nle "
                "%.1e)  |M|_F %.6e (ref %.6e, rel err %.1e)\n",
                r.name.c_str(), c.label.c_str(), tau.norm(), c.tau.norm(), e_tau, bias.norm(),
                e_bias, e_nle, M.norm(), c.M.norm(), e_m);
    worst = std::max({worst, e_tau, e_bias, e_nle, e_m});
  }
  return worst;
}

double thread_ns() {
  timespec ts;
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) die("clock_gettime failed");
  return ts.tv_sec * 1e9 + ts.tv_nsec;
}

volatile double g_sink;

// One timed kernel: `batch` makes BATCH calls on BATCH different states and returns a sum of
// results (kept in g_sink, so nothing is optimised away).
struct Kernel {
  std::function<double()> batch;
  long reps = 1;
  double best = std::numeric_limits<double>::infinity();  // ns per call
  double sink = 0.0;

  // Warm-up, then the repetitions that make one sample last about `sample_ns`.
  void calibrate(double sample_ns) {
    for (int i = 0; i < 3; ++i) sink += batch();
    for (reps = 1;; reps *= 2) {
      double t0 = thread_ns();
      for (long i = 0; i < reps; ++i) sink += batch();
      double dt = thread_ns() - t0;
      if (dt >= sample_ns / 8) {
        reps = std::max(1L, static_cast<long>(std::ceil(reps * sample_ns / dt)));
        return;
      }
    }
  }

  void sample() {
    double t0 = thread_ns();
    for (long i = 0; i < reps; ++i) sink += batch();
    double dt = thread_ns() - t0;
    best = std::min(best, dt / (static_cast<double>(reps) * BATCH));
    g_sink = sink;
  }
};

enum { RNEA, RNEA_A0, NLE, CRBA_FULL, CRBA_UPPER, KERNELS };

// Everything one robot's kernels use.
struct Bench {
  const Robot *robot;
  pinocchio::Model model;
  pinocchio::Data data;
  std::vector<Eigen::VectorXd> Q, V, A;
  Eigen::VectorXd zero;
  Kernel kernels[KERNELS];

  explicit Bench(const Robot &r) : robot(&r), model(build_model(r)), data(model) {
    std::mt19937_64 rng(0x5eed0000u + r.n);
    std::uniform_real_distribution<double> uq(-M_PI, M_PI), uv(-3.0, 3.0), ua(-10.0, 10.0);
    for (int s = 0; s < BATCH; ++s) {
      Eigen::VectorXd q(r.n), v(r.n), a(r.n);
      for (int i = 0; i < r.n; ++i) {
        q[i] = uq(rng);
        v[i] = uv(rng);
        a[i] = ua(rng);
      }
      Q.push_back(q);
      V.push_back(v);
      A.push_back(a);
    }
    zero = Eigen::VectorXd::Zero(r.n);
    const int last = r.n - 1;
    kernels[RNEA].batch = [this, last] {
      double s = 0.0;
      for (int i = 0; i < BATCH; ++i) s += call_rnea(model, data, Q[i], V[i], A[i])[last];
      return s;
    };
    kernels[RNEA_A0].batch = [this, last] {
      double s = 0.0;
      for (int i = 0; i < BATCH; ++i) s += call_rnea(model, data, Q[i], V[i], zero)[last];
      return s;
    };
    kernels[NLE].batch = [this, last] {
      double s = 0.0;
      for (int i = 0; i < BATCH; ++i) s += call_nle(model, data, Q[i], V[i])[last];
      return s;
    };
    kernels[CRBA_FULL].batch = [this, last] {
      double s = 0.0;
      for (int i = 0; i < BATCH; ++i) {
        call_crba(model, data, Q[i]);
        fill_lower(data.M);
        s += data.M(last, 0);
      }
      return s;
    };
    kernels[CRBA_UPPER].batch = [this, last] {
      double s = 0.0;
      for (int i = 0; i < BATCH; ++i) s += call_crba(model, data, Q[i])(0, last);
      return s;
    };
  }
  Bench(const Bench &) = delete;
  Bench &operator=(const Bench &) = delete;
};

}  // namespace

int main(int argc, char **argv) {
  if (argc < 2) die("usage: bench PARAMS.txt [--samples N] [--sample-ms MS]");
  int samples = 50;
  double sample_ms = 10.0;
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--samples" && i + 1 < argc) samples = std::atoi(argv[++i]);
    else if (arg == "--sample-ms" && i + 1 < argc) sample_ms = std::atof(argv[++i]);
    else die("unknown argument " + arg);
  }
  if (samples < 1 || !(sample_ms > 0)) die("bad --samples or --sample-ms");
  std::vector<Robot> robots = read_params(argv[1]);

#ifdef BENCH_USE_LIBRARY
  const char *variant = "calls into the wheel's libpinocchio_default.so (explicit instantiations)";
#else
  const char *variant = "compiled from the headers with this binary's flags";
#endif
  std::printf("Pinocchio %s, Eigen %d.%d.%d; %s\n", PINOCCHIO_VERSION, EIGEN_WORLD_VERSION,
              EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, variant);
  std::printf("\nCorrectness (Pinocchio against gen_params.py's d'Alembert reference; relative "
              "errors are max|diff| / max|ref|, for b / max(max|b|, max|tau|)):\n");
  double worst = 0.0;
  for (const Robot &r : robots) {
    pinocchio::Model model = build_model(r);
    pinocchio::Data data(model);
    if (model.nq != r.n || model.nv != r.n) die(r.name + ": model has the wrong size");
    worst = std::max(worst, check(r, model, data));
  }
  if (!(worst <= TOLERANCE)) {
    std::printf("FAILED: worst relative error %.3e > %.0e\n", worst, TOLERANCE);
    return 1;
  }
  std::printf("All match (worst relative error %.1e <= %.0e).\n", worst, TOLERANCE);

  std::printf("\nTiming: %d samples of ~%.1f ms per kernel, interleaved over all kernels and "
              "arms; batch of %d states; thread CPU time; fastest sample; ns per call.\n",
              samples, sample_ms, BATCH);
  std::vector<std::unique_ptr<Bench>> benches;
  for (const Robot &r : robots)
    if (r.gravity == 0.0)  // the benchmark arms are the horizontal ones
      benches.push_back(std::make_unique<Bench>(r));
  std::sort(benches.begin(), benches.end(),
            [](const auto &a, const auto &b) { return a->robot->n < b->robot->n; });
  const double sample_ns = sample_ms * 1e6;
  for (auto &b : benches)
    for (Kernel &k : b->kernels) k.calibrate(sample_ns);
  // Sample s of every kernel before sample s + 1 of any, so that a burst of load on the shared
  // machine costs each kernel a few samples rather than all of one kernel's.
  for (int s = 0; s < samples; ++s)
    for (auto &b : benches)
      for (Kernel &k : b->kernels) k.sample();

  std::printf("\n| n | pinocchio RNEA (ns) | pinocchio RNEA qdd=0 (ns) | pinocchio CRBA (ns) |\n");
  std::printf("|---:|---:|---:|---:|\n");
  for (auto &b : benches)
    std::printf("| %d | %.1f | %.1f | %.1f |\n", b->robot->n, b->kernels[RNEA].best,
                b->kernels[RNEA_A0].best, b->kernels[CRBA_FULL].best);
  std::printf("\nCRBA above includes filling the lower triangle (full symmetric M). Also:\n\n");
  std::printf("| n | nonLinearEffects (ns) | CRBA upper triangle only (ns) |\n");
  std::printf("|---:|---:|---:|\n");
  for (auto &b : benches)
    std::printf("| %d | %.1f | %.1f |\n", b->robot->n, b->kernels[NLE].best,
                b->kernels[CRBA_UPPER].best);
  return 0;
}
