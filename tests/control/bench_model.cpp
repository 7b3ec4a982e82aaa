// Cost of one cycle's kinematics for the 12-DoF biped: FK of every frame, the Jacobian of every
// frame, CoM (and, for ours, the CoM Jacobian), ours vs orocos-KDL doing the same work on the
// same URDF. Not part of ctest; run build/<x>/bin/bench_model. Also compiled into bench_cycle
// (STRIDE_BENCH_NO_MAIN), which runs it next to the full cycle and prints the KDL / ours ratio.
#include <benchmark/benchmark.h>

#include <random>

#include "kdl_reference.hpp"
#include "stride/control/robot_model.hpp"

namespace stride::control {
namespace {

struct Fixture {
  std::string urdf = test::read_text_file(STRIDE_BIPED_URDF);
  RobotModel model = RobotModel::from_urdf_string(urdf);
  test::RandomState state;
  Fixture() {
    std::mt19937 rng(1);
    state = test::random_state(model, rng);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Stride_FkAllJacobiansCom(benchmark::State& st) {
  Fixture& fx = fixture();
  RobotModel model = fx.model;
  Eigen::MatrixXd J(6, model.num_dofs()), J_com(3, model.num_dofs());
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    model.update(fx.state.world_T_base, fx.state.q_rad);
    for (int f = 0; f < model.num_frames(); ++f) {
      model.frame_jacobian(f, J);
      benchmark::DoNotOptimize(J.data());
    }
    benchmark::DoNotOptimize(model.com_world().data());
  }
  st.counters["frames"] = model.num_frames();
}
BENCHMARK(BM_Stride_FkAllJacobiansCom);

// Split of the above: FK of all frames + CoM only, and one frame Jacobian.
void BM_Stride_UpdateOnly(benchmark::State& st) {
  Fixture& fx = fixture();
  RobotModel model = fx.model;
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    model.update(fx.state.world_T_base, fx.state.q_rad);
    benchmark::DoNotOptimize(model.com_world().data());
  }
}
BENCHMARK(BM_Stride_UpdateOnly);

void BM_Stride_OneSoleJacobian(benchmark::State& st) {
  Fixture& fx = fixture();
  RobotModel model = fx.model;
  model.update(fx.state.world_T_base, fx.state.q_rad);
  const int sole = model.require_frame("l_sole");
  Eigen::MatrixXd J(6, model.num_dofs());
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    model.frame_jacobian(sole, J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_Stride_OneSoleJacobian);

void BM_Stride_FkAllJacobiansComAndComJacobian(benchmark::State& st) {
  Fixture& fx = fixture();
  RobotModel model = fx.model;
  Eigen::MatrixXd J(6, model.num_dofs()), J_com(3, model.num_dofs());
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    model.update(fx.state.world_T_base, fx.state.q_rad);
    for (int f = 0; f < model.num_frames(); ++f) {
      model.frame_jacobian(f, J);
      benchmark::DoNotOptimize(J.data());
    }
    model.com_jacobian(J_com);
    benchmark::DoNotOptimize(J_com.data());
  }
}
BENCHMARK(BM_Stride_FkAllJacobiansComAndComJacobian);

// KDL tree solvers on the parsed tree (root `world`, the floating joint made fixed): no floating
// base, so no base columns and no world transform, which is less work than ours. The tree FK
// solver computes one segment per call, walking from the root.
void BM_Kdl_Tree_FkAllJacobiansCom(benchmark::State& st) {
  Fixture& fx = fixture();
  KDL::Tree tree;
  kdl_parser::treeFromString(fx.urdf, tree);
  KDL::TreeFkSolverPos_recursive fk(tree);
  KDL::TreeJntToJacSolver jac(tree);
  KDL::JntArray q(tree.getNrOfJoints());
  std::vector<std::string> names;
  std::vector<KDL::Vector> cogs;
  std::vector<double> masses;
  for (const auto& [name, element] : tree.getSegments()) {
    if (name == tree.getRootSegment()->first) continue;
    names.push_back(name);
    masses.push_back(GetTreeElementSegment(element).getInertia().getMass());
    cogs.push_back(GetTreeElementSegment(element).getInertia().getCOG());
    const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
    if (j.getType() != KDL::Joint::None) {
      q(GetTreeElementQNr(element)) = fx.state.q_rad[fx.model.require_joint(j.getName())];
    }
  }
  KDL::Jacobian J(tree.getNrOfJoints());
  KDL::Frame F;
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    KDL::Vector mc = KDL::Vector::Zero();
    double m = 0.0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      fk.JntToCart(q, F, names[i]);
      jac.JntToJac(q, J, names[i]);
      mc = mc + masses[i] * (F * cogs[i]);
      m += masses[i];
      benchmark::DoNotOptimize(J.data.data());
    }
    KDL::Vector c = mc / m;
    benchmark::DoNotOptimize(c);
  }
  st.counters["frames"] = static_cast<double>(names.size());
}
BENCHMARK(BM_Kdl_Tree_FkAllJacobiansCom);

// KDL chain solvers per leaf (pelvis -> sole, F/T sensor, camera, IMU): one FK call gives every
// segment frame of the chain, then one Jacobian call per segment. KDL's best case here.
void BM_Kdl_Chains_FkAllJacobiansCom(benchmark::State& st) {
  Fixture& fx = fixture();
  KDL::Tree tree;
  kdl_parser::treeFromString(fx.urdf, tree);
  struct ChainWork {
    KDL::Chain chain;
    std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
    std::unique_ptr<KDL::ChainJntToJacSolver> jac;
    KDL::JntArray q;
    std::vector<KDL::Frame> frames;
    KDL::Jacobian J;
    int first_segment = 0;  // segments before this were already handled by another chain
  };
  // Heap-allocated so the solvers' references to their chain stay valid.
  std::vector<std::unique_ptr<ChainWork>> chains;
  const char* leaves[] = {"l_sole",      "l_ft_sensor", "r_sole",
                          "r_ft_sensor", "head_camera", "imu_link"};
  for (const char* leaf : leaves) {
    auto owned = std::make_unique<ChainWork>();
    ChainWork& w = *owned;
    if (!tree.getChain("pelvis", leaf, w.chain)) st.SkipWithError("no KDL chain");
    w.q = KDL::JntArray(w.chain.getNrOfJoints());
    int k = 0;
    for (unsigned s = 0; s < w.chain.getNrOfSegments(); ++s) {
      const KDL::Joint& j = w.chain.getSegment(s).getJoint();
      if (j.getType() != KDL::Joint::None)
        w.q(k++) = fx.state.q_rad[fx.model.require_joint(j.getName())];
    }
    w.frames.resize(w.chain.getNrOfSegments());
    w.J.resize(w.chain.getNrOfJoints());
    // The F/T chains repeat the leg of the sole chain: only their last segment is new work.
    const std::string leaf_name(leaf);
    w.first_segment = leaf_name.find("ft_sensor") != std::string::npos
                          ? static_cast<int>(w.chain.getNrOfSegments()) - 1
                          : 0;
    w.fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(w.chain);
    w.jac = std::make_unique<KDL::ChainJntToJacSolver>(w.chain);
    chains.push_back(std::move(owned));
  }
  for (auto _ : st) {  // NOLINT(clang-analyzer-deadcode.DeadStores): benchmark idiom
    KDL::Vector mc = KDL::Vector::Zero();
    double m = 0.0;
    for (auto& owned : chains) {
      ChainWork& w = *owned;
      w.fk->JntToCart(w.q, w.frames);
      for (int s = w.first_segment; s < static_cast<int>(w.chain.getNrOfSegments()); ++s) {
        w.jac->JntToJac(w.q, w.J, s + 1);
        benchmark::DoNotOptimize(w.J.data.data());
        const KDL::RigidBodyInertia& I = w.chain.getSegment(s).getInertia();
        mc = mc + I.getMass() * (w.frames[s] * I.getCOG());
        m += I.getMass();
      }
    }
    KDL::Vector c = mc / m;
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_Kdl_Chains_FkAllJacobiansCom);

}  // namespace
}  // namespace stride::control

#ifndef STRIDE_BENCH_NO_MAIN
BENCHMARK_MAIN();
#endif
