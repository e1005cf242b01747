// Every residual type's analytic Jacobians [Rx Ru] against central differences on the state
// manifold, through one factory loop. The residuals read the kinematics and the contact forces
// from a ContactActionModel's data, so the finite differences re-run the model (kernels and all)
// at each perturbed (x, u). The contact-force terms go through the derivative kernels'
// dlambda/d(q, v, tau); on the impulse node through dImpulse/d(q, v).
#include <gtest/gtest.h>

#include <functional>

#include "talos_fixture.hpp"

using namespace runtime;

namespace {

struct Case {
  std::string name;
  std::string contact_set;  // "" flight; "impulse:<set>" impulse node
  std::function<std::shared_ptr<Residual>(const rt_talos::Talos&, const VectorXd& x)> make;
};

std::vector<Case> factory() {
  using T = rt_talos::Talos;
  std::vector<Case> c;
  c.push_back({"state", "feet_2x6d", [](const T& t, const VectorXd& x) {
                 std::mt19937 g(5);
                 return std::make_shared<ResidualState>(t.state, t.randomState(g, 0.3, 0.3));
                 (void)x;
               }});
  c.push_back({"control", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualControl>(VectorXd::LinSpaced(t.nu(), -3, 3));
               }});
  c.push_back({"joint_position", "feet_2x6d",
               [](const T& t, const VectorXd&) { return std::make_shared<ResidualJointPosition>(*t.robot); }});
  c.push_back({"joint_velocity", "feet_2x6d",
               [](const T& t, const VectorXd&) { return std::make_shared<ResidualJointVelocity>(*t.robot); }});
  c.push_back({"com", "feet_2x6d",
               [](const T&, const VectorXd&) { return std::make_shared<ResidualCoM>(Eigen::Vector3d(0.1, -0.05, 0.8)); }});
  c.push_back({"frame_placement", "feet_2x6d", [](const T& t, const VectorXd&) {
                 const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
                 return std::make_shared<ResidualFramePlacement>(t.frame("wrist_right_ft_tool_link"),
                                                                 Eigen::Vector3d(0.4, -0.3, 1.0), R);
               }});
  c.push_back({"frame_translation", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualFrameTranslation>(t.frame("wrist_left_ft_tool_link"),
                                                                   Eigen::Vector3d(0.3, 0.3, 0.9));
               }});
  c.push_back({"frame_axis", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualFrameAxis>(t.frame("right_gripper_tip"), Eigen::Vector3d(0.2, -0.3, 1),
                                                            Eigen::Vector3d(0.1, 0, 1));
               }});
  for (const char* f : {"left_sole_link", "right_sole_link"})
    c.push_back({std::string("frame_velocity ") + f, "right_foot_6d", [f](const T& t, const VectorXd&) {
                   Eigen::Matrix<double, 6, 1> ref;
                   ref << 0.1, 0, -0.2, 0, 0.3, 0;
                   return std::make_shared<ResidualFrameVelocity>(*t.robot, t.frame(f), ref);
                 }});
  c.push_back({"contact_normal_force left foot", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualContactNormalForce>(t.frame("left_sole_link"));
               }});
  c.push_back({"contact_normal_force right hand (3D)", "feet_2x6d_right_hand_3d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualContactNormalForce>(t.frame("right_gripper_tip"));
               }});
  c.push_back({"friction_cone right foot", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualFrictionCone>(t.frame("right_sole_link"));
               }});
  c.push_back({"friction_cone left foot, impulse", "impulse:feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualFrictionCone>(t.frame("left_sole_link"), 0.5, false);
               }});
  c.push_back({"contact_force right hand, impulse", "impulse:feet_2x6d_right_hand_3d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualContactForce>(t.frame("right_gripper_tip"));
               }});
  c.push_back({"contact_force right hand about a reference", "feet_2x6d_right_hand_3d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualContactForce>(t.frame("right_gripper_tip"), Eigen::Vector3d(3, -2, 50));
               }});
  c.push_back({"center_of_pressure left foot", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualCenterOfPressure>(t.frame("left_sole_link"), 0.09, 0.055);
               }});
  c.push_back({"center_of_pressure right foot, impulse", "impulse:feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualCenterOfPressure>(t.frame("right_sole_link"), 0.09, 0.055);
               }});
  c.push_back({"yaw_moment left foot", "feet_2x6d", [](const T& t, const VectorXd&) {
                 return std::make_shared<ResidualYawMoment>(t.frame("left_sole_link"), 0.09, 0.055, 0.7);
               }});
  c.push_back({"visual_points pixels", "left_foot_6d", [](const T& t, const VectorXd& x) {
                 // four points 1.5-2 m in front of the camera at x, s* elsewhere in the image
                 const int cam = t.frame("rgbd_rgb_optical_frame");
                 VectorXd X(12 * t.robot->nFrames());
                 t.robot->frame_placements(x.data(), X.data());
                 const Eigen::Vector3d p = X.segment<3>(12 * cam);
                 const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix3d>(X.data() + 12 * cam + 3);
                 Eigen::Matrix3Xd P(3, 4);
                 P.col(0) = p + R * Eigen::Vector3d(0.2, 0.1, 1.5);
                 P.col(1) = p + R * Eigen::Vector3d(-0.3, 0.1, 1.8);
                 P.col(2) = p + R * Eigen::Vector3d(0.1, -0.2, 2.0);
                 P.col(3) = p + R * Eigen::Vector3d(-0.1, -0.1, 1.6);
                 return std::make_shared<ResidualVisualPoints>(cam, P, VectorXd::Constant(8, 300.0));
               }});
  c.push_back({"visual_points normalized", "", [](const T& t, const VectorXd& x) {
                 const int cam = t.frame("rgbd_rgb_optical_frame");
                 VectorXd X(12 * t.robot->nFrames());
                 t.robot->frame_placements(x.data(), X.data());
                 const Eigen::Vector3d p = X.segment<3>(12 * cam);
                 const Eigen::Matrix3d R = Eigen::Map<const Eigen::Matrix3d>(X.data() + 12 * cam + 3);
                 Eigen::Matrix3Xd P(3, 2);
                 P.col(0) = p + R * Eigen::Vector3d(0.4, 0.3, 1.2);
                 P.col(1) = p + R * Eigen::Vector3d(-0.2, 0.2, 0.9);
                 return std::make_shared<ResidualVisualPoints>(cam, P, VectorXd::Zero(4), PinholeCamera{}, false);
               }});
  return c;
}

// The model that evaluates the residual's inputs, with the residual as its only cost.
std::shared_ptr<MultibodyActionModel> host(const rt_talos::Talos& t, const std::string& set,
                                           std::shared_ptr<Residual> r, const VectorXd& x) {
  const bool impulse = set.rfind("impulse:", 0) == 0;
  const std::string s = impulse ? set.substr(8) : set;
  auto costs = std::make_shared<CostStack>(2 * t.nv(), impulse ? 0 : t.nu());
  costs->add("term", std::move(r));
  if (impulse) return std::make_shared<ImpulseActionModel>(t.state, t.robot, s, costs);
  return std::make_shared<ContactActionModel>(t.state, t.robot, s, costs, 0.01, Eigen::Vector2d(0, 20),
                                              t.contactRef(s, x.head(t.nq())));
}

}  // namespace

TEST(TalosResiduals, JacobiansMatchFiniteDifferences) {
  const rt_talos::Talos t;
  std::mt19937 g(11);
  const double h = 1e-6;
  for (const Case& c : factory()) {
    for (int trial = 0; trial < 3; ++trial) {
      const VectorXd x = t.randomState(g);
      const std::shared_ptr<Residual> res = c.make(t, x);
      const auto model = host(t, c.contact_set, res, x);
      const int nu = model->nu(), ndx = model->ndx(), nr = res->nr();
      const VectorXd u = nu > 0 ? t.randomControl(g) : VectorXd();
      auto d = model->createData(nu);
      auto dp = model->createData(nu);
      auto& md = static_cast<MultibodyActionData&>(*d);
      auto& mp = static_cast<MultibodyActionData&>(*dp);
      model->calc(*d, x, u);
      model->calcDiff(*d, x, u);
      MatrixXd Rx(nr, ndx), Ru(nr, nu);
      res->calcDiff(md.mb, x, u, Rx, Ru);
      VectorXd rp(nr), rm(nr), xp(x.size()), dx(ndx);
      MatrixXd Nx(nr, ndx), Nu(nr, nu);
      auto eval = [&](const VectorXd& xe, const VectorXd& ue, VectorXd& r) {
        model->calc(*dp, xe, ue);
        res->calc(mp.mb, xe, ue, r);
      };
      for (int i = 0; i < ndx; ++i) {
        dx.setZero();
        dx[i] = h;
        t.state->integrate(x, dx, xp);
        eval(xp, u, rp);
        dx[i] = -h;
        t.state->integrate(x, dx, xp);
        eval(xp, u, rm);
        Nx.col(i) = (rp - rm) / (2 * h);
      }
      for (int j = 0; j < nu; ++j) {
        VectorXd up = u, um = u;
        up[j] += h;
        um[j] -= h;
        eval(x, up, rp);
        eval(x, um, rm);
        Nu.col(j) = (rp - rm) / (2 * h);
      }
      const double scale = std::max(1.0, std::max(Nx.lpNorm<Eigen::Infinity>(), nu ? Nu.lpNorm<Eigen::Infinity>() : 0.0));
      const double ex = (Rx - Nx).lpNorm<Eigen::Infinity>() / scale;
      const double eu = nu ? (Ru - Nu).lpNorm<Eigen::Infinity>() / scale : 0.0;
      EXPECT_LT(ex, 1e-6) << c.name << " trial " << trial << " Rx";
      EXPECT_LT(eu, 1e-6) << c.name << " trial " << trial << " Ru";
      // not vacuous: the residual moves with the state
      EXPECT_GT(Nx.lpNorm<Eigen::Infinity>() + (nu ? Nu.lpNorm<Eigen::Infinity>() : 0.0), 1e-3) << c.name;
      if (trial == 0) std::printf("%-40s nr %3d  max |dR| %.3g  rel err Rx %.2e Ru %.2e\n", c.name.c_str(), nr, scale, ex, eu);
    }
  }
}
