// Pinocchio side of zerog's peer benchmark.
//
// usage: pinocchio_bench URDF TIP STATES_FILE [--iters K] [--repeats R]
//                        [--seconds S] [--algos a,b,...] [--dump]
//
// Builds a fixed-base Pinocchio model from URDF (the URDF root link is the
// base, Pinocchio's "universe"), locks at neutral every joint that is not on
// the root->TIP path (buildReducedModel), reads STATES_FILE and times, for each
// algorithm, K passes over all the states, R times; it prints the median
// nanoseconds per call:
//
//   pinocchio version 4.1.0
//   pinocchio <algo> <ns_per_call> <checksum>
//
// checksum: over one pass over all states, the sum of each output's digest
// (the sum of a vector's entries; the sum of a matrix's first row), so that
// the work cannot be optimised away and two builds can be compared.
//
// STATES_FILE: first line "dof nstates", then one line per state with 4*dof
// doubles "q qd qdd tau" in zerog's coordinates. A continuous joint has ONE
// angle theta there; Pinocchio's unbounded revolute joint wants
// (cos theta, sin theta) in q, which is converted here. The dofs are taken in
// Pinocchio's joint order, which for the single root->TIP chain left after
// locking is the path order, root first.
//
// Conventions of Pinocchio 4.1 (see the headers):
//   * crba() defaults to Convention::LOCAL and fills only the upper triangle
//     of data.M (the strictly lower part is left untouched); it adds
//     model.armature to the diagonal (zero for URDF models).
//   * aba() defaults to Convention::LOCAL; rnea() and aba() also include
//     model.armature (zero here).
//   * Gravity is model.gravity, (0, 0, -9.81) by default.
//
// Everything is compiled header-only (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
// is NOT defined), so the algorithms are instantiated and optimised in this
// translation unit; only the URDF parser comes from libpinocchio_parsers.

#include <pinocchio/parsers/urdf.hpp>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/config.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{

  typedef pinocchio::Model Model;
  typedef pinocchio::Data Data;
  typedef Eigen::VectorXd Vec;

  // Compiler barrier: the optimiser must assume that the memory behind p is
  // read and written here, so the call producing it can be neither removed nor
  // hoisted out of the loop.
  inline void escape(const void * p)
  {
    asm volatile("" : : "g"(p) : "memory");
  }

  [[noreturn]] void die(const std::string & msg)
  {
    std::cerr << "pinocchio_bench: " << msg << std::endl;
    std::exit(2);
  }

  struct States
  {
    std::vector<Vec> q, v, a, tau; // q in Pinocchio's nq coordinates
  };

  // Reads the states file and converts zerog's q (one angle per continuous
  // joint) into Pinocchio's configuration vector.
  States read_states(const std::string & path, const Model & model)
  {
    std::ifstream in(path);
    if (!in)
      die("cannot open states file " + path);
    long dof = -1, n = -1;
    if (!(in >> dof >> n) || dof < 0 || n <= 0)
      die("bad header in " + path + " (want: dof nstates)");
    if (dof != model.nv)
    {
      std::ostringstream os;
      os << "states file has dof " << dof << " but the reduced model has nv " << model.nv;
      die(os.str());
    }
    States s;
    std::vector<double> row(4 * dof);
    for (long k = 0; k < n; ++k)
    {
      for (long i = 0; i < 4 * dof; ++i)
        if (!(in >> row[i]))
        {
          std::ostringstream os;
          os << "states file " << path << ": state " << k << " is short";
          die(os.str());
        }
      Vec qz = Eigen::Map<Vec>(row.data(), dof);
      Vec q(model.nq);
      for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
      {
        const auto & jm = model.joints[j];
        const int iq = jm.idx_q(), iv = jm.idx_v();
        if (jm.nq() == jm.nv())
          q.segment(iq, jm.nq()) = qz.segment(iv, jm.nv());
        else if (jm.nq() == 2 && jm.nv() == 1)
        { // continuous (unbounded revolute): theta -> (cos, sin)
          q[iq] = std::cos(qz[iv]);
          q[iq + 1] = std::sin(qz[iv]);
        }
        else
          die("unsupported joint kind " + jm.shortname() + " (" + model.names[j] + ")");
      }
      s.q.push_back(q);
      s.v.push_back(Eigen::Map<Vec>(row.data() + dof, dof));
      s.a.push_back(Eigen::Map<Vec>(row.data() + 2 * dof, dof));
      s.tau.push_back(Eigen::Map<Vec>(row.data() + 3 * dof, dof));
    }
    return s;
  }

  // Fixed-base model from URDF, reduced to the root->tip chain.
  Model build_chain_model(const std::string & urdf, const std::string & tip)
  {
    Model full;
    pinocchio::urdf::buildModel(urdf, full); // fixed base: root link is the universe
    pinocchio::FrameIndex fid = full.getFrameId(tip, pinocchio::BODY);
    if (fid >= full.frames.size())
      fid = full.getFrameId(tip);
    if (fid >= full.frames.size())
      die("no link or frame named " + tip + " in " + urdf);
    const pinocchio::JointIndex tip_joint = full.frames[fid].parentJoint;
    // supports[j]: the joints from the universe (0) down to j.
    const std::vector<pinocchio::JointIndex> & path = full.supports[tip_joint];
    const std::set<pinocchio::JointIndex> on_path(path.begin(), path.end());
    std::vector<pinocchio::JointIndex> lock;
    for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)full.njoints; ++j)
      if (!on_path.count(j))
        lock.push_back(j);
    if (lock.empty())
      return full;
    Model reduced;
    pinocchio::buildReducedModel(full, lock, pinocchio::neutral(full), reduced);
    std::cerr << "pinocchio_bench: locked " << lock.size() << " joint(s) off the path to " << tip
              << std::endl;
    return reduced;
  }

  // Small, cheap, deterministic reductions of the outputs for the checksum.
  inline double sum(const Vec & x)
  {
    return x.sum();
  }
  inline double row0(const Eigen::MatrixXd & m)
  {
    return m.row(0).sum();
  }

  double now_ns()
  {
    return (double)std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
  }

  // Times the algorithm: R repeats of K passes over all states; returns the
  // median ns per call; checksum gets the sum of the outputs' digests over
  // one pass over all states.
  template<typename F>
  double time_algo(F && f, std::size_t nstates, long iters, int repeats, double seconds, double & checksum)
  {
    double cs = 0.0;
    auto pass = [&](long k) {
      for (long it = 0; it < k; ++it)
        for (std::size_t s = 0; s < nstates; ++s)
        {
          cs += f(s);
          escape(&cs);
        }
    };
    // Warm-up and calibration pass; its digest (one pass over all states) is
    // the reported checksum, so it does not depend on K.
    double t0 = now_ns();
    pass(1);
    double one = std::max(now_ns() - t0, 1.0);
    checksum = cs;
    if (iters <= 0)
    {
      double budget = seconds * 1e9 / repeats;
      iters = std::max(1L, (long)std::llround(budget / one));
    }
    std::vector<double> per_call;
    for (int r = 0; r < repeats; ++r)
    {
      cs = 0.0;
      double a = now_ns();
      pass(iters);
      double b = now_ns();
      per_call.push_back((b - a) / ((double)iters * (double)nstates));
    }
    escape(&cs);
    std::sort(per_call.begin(), per_call.end());
    const std::size_t m = per_call.size();
    return m % 2 ? per_call[m / 2] : 0.5 * (per_call[m / 2 - 1] + per_call[m / 2]);
  }

  void dump(const std::string & name, const Eigen::MatrixXd & m)
  {
    std::cout << "pinocchio dump " << name << " " << m.rows() << " " << m.cols();
    std::cout.precision(17);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        std::cout << " " << m(i, j);
    std::cout << "\n";
  }

} // namespace

int main(int argc, char ** argv)
{
  std::vector<std::string> pos;
  long iters = 0;
  int repeats = 7;
  double seconds = 0.3;
  bool want_dump = false;
  std::string algos_arg;
  for (int i = 1; i < argc; ++i)
  {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
        die("missing value after " + a);
      return argv[++i];
    };
    if (a == "--iters")
      iters = std::atol(next().c_str());
    else if (a == "--repeats")
      repeats = std::max(1, std::atoi(next().c_str()));
    else if (a == "--seconds")
      seconds = std::atof(next().c_str());
    else if (a == "--algos")
      algos_arg = next();
    else if (a == "--dump")
      want_dump = true;
    else if (a == "-h" || a == "--help")
    {
      std::cout << "usage: pinocchio_bench URDF TIP STATES_FILE [--iters K] [--repeats R] "
                   "[--seconds S] [--algos a,b,...] [--dump]\n"
                   "  --iters K    passes over all states per repeat (default: so that each\n"
                   "               algorithm runs about S seconds in all)\n"
                   "  --repeats R  repeats; the median is reported (default 7)\n"
                   "  --seconds S  time budget per algorithm without --iters (default 0.3)\n"
                   "  --algos      comma-separated subset of rnea,gravity,mass_matrix,coriolis,\n"
                   "               forward_dynamics,regressor\n"
                   "  --dump       also print every output for the first state\n";
      return 0;
    }
    else if (!a.empty() && a[0] == '-')
      die("unknown option " + a);
    else
      pos.push_back(a);
  }
  if (pos.size() != 3)
    die("usage: pinocchio_bench URDF TIP STATES_FILE [--iters K] (see --help)");

  std::cout << "pinocchio version " << PINOCCHIO_VERSION << std::endl;

  const Model model = build_chain_model(pos[0], pos[1]);
  Data data(model);
  const States st = read_states(pos[2], model);
  const std::size_t n = st.q.size();

  const std::vector<std::string> names = {"rnea",     "gravity",          "mass_matrix",
                                           "coriolis", "forward_dynamics", "regressor"};
  std::set<std::string> wanted;
  if (!algos_arg.empty())
  {
    std::stringstream ss(algos_arg);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty())
        wanted.insert(item);
    for (const auto & w : wanted)
      if (std::find(names.begin(), names.end(), w) == names.end())
        die("unknown algorithm " + w);
  }

  if (want_dump)
  {
    const Vec &q = st.q[0], &v = st.v[0], &a = st.a[0], &tau = st.tau[0];
    dump("q_pinocchio", q.transpose());
    dump("rnea", pinocchio::rnea(model, data, q, v, a).transpose());
    dump("gravity", pinocchio::computeGeneralizedGravity(model, data, q).transpose());
    Eigen::MatrixXd M = pinocchio::crba(model, data, q);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    dump("mass_matrix", M);
    dump("coriolis", pinocchio::computeCoriolisMatrix(model, data, q, v));
    dump("forward_dynamics", pinocchio::aba(model, data, q, v, tau).transpose());
    dump("regressor", pinocchio::computeJointTorqueRegressor(model, data, q, v, a));
    Eigen::VectorXd pi(10 * (model.njoints - 1));
    for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
      pi.segment<10>(10 * (j - 1)) = model.inertias[j].toDynamicParameters();
    dump("dynamic_parameters", pi.transpose());
    std::cout.flush();
  }

  // Each lambda is passed to the time_algo template directly (no std::function),
  // so the call is as direct as Rust's closure on the zerog side.
  auto bench = [&](const char * name, auto && f) {
    if (!wanted.empty() && !wanted.count(name))
      return;
    double checksum = 0.0;
    const double ns = time_algo(f, n, iters, repeats, seconds, checksum);
    std::printf("pinocchio %s %.2f %.17g\n", name, ns, checksum);
    std::fflush(stdout);
  };
  bench("rnea", [&](std::size_t s) {
    return sum(pinocchio::rnea(model, data, st.q[s], st.v[s], st.a[s]));
  });
  bench("gravity", [&](std::size_t s) {
    return sum(pinocchio::computeGeneralizedGravity(model, data, st.q[s]));
  });
  bench("mass_matrix", [&](std::size_t s) { return row0(pinocchio::crba(model, data, st.q[s])); });
  bench("coriolis", [&](std::size_t s) {
    return row0(pinocchio::computeCoriolisMatrix(model, data, st.q[s], st.v[s]));
  });
  bench("forward_dynamics", [&](std::size_t s) {
    return sum(pinocchio::aba(model, data, st.q[s], st.v[s], st.tau[s]));
  });
  bench("regressor", [&](std::size_t s) {
    return row0(pinocchio::computeJointTorqueRegressor(model, data, st.q[s], st.v[s], st.a[s]));
  });
  return 0;
}
