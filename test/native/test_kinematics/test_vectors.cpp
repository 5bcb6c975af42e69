// The shared vectors of test/vectors/kinematics.json (Python, double): C++ float must agree.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "kin_test_util.h"

using namespace kintest;
using nlohmann::json;

namespace {

// The suites run from the repository root (make, pio test); the file is required: a missing
// or unreadable file fails every test here.
bool load(json* out) {
  for (const char* path : {"test/vectors/kinematics.json", "../test/vectors/kinematics.json",
                           "../../test/vectors/kinematics.json"}) {
    std::ifstream f(path);
    if (!f) continue;
    *out = json::parse(f, nullptr, false);
    return !out->is_discarded();
  }
  return false;
}

class Vectors : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(load(&v_)) << "test/vectors/kinematics.json missing or unreadable";
    const json& a = v_.at("arm");
    for (int i = 0; i < 4; ++i) {
      arm_.link_mm[i] = a.at("link_mm")[i].get<float>();
      arm_.min_rad[i] = a.at("min_rad")[i].get<float>();
      arm_.max_rad[i] = a.at("max_rad")[i].get<float>();
    }
    arm_.base_height_mm = a.at("base_height_mm").get<float>();
  }
  static Joints joints(const json& q) {
    Joints j;
    for (int i = 0; i < 4; ++i) j.rad[i] = q[i].get<float>();
    return j;
  }
  json v_;
  ArmModel arm_;
};

bool near_limit(const ArmModel& arm, const Joints& q) {
  for (int i = 0; i < 4; ++i) {
    if (fabsf(q.rad[i] - arm.min_rad[i]) < 1e-5f || fabsf(q.rad[i] - arm.max_rad[i]) < 1e-5f)
      return true;
  }
  return false;
}

}  // namespace

TEST_F(Vectors, ArmIsTheDefault) {
  const ArmModel& d = default_arm();
  for (int i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(arm_.link_mm[i], d.link_mm[i]);
    EXPECT_FLOAT_EQ(arm_.min_rad[i], d.min_rad[i]);
    EXPECT_FLOAT_EQ(arm_.max_rad[i], d.max_rad[i]);
  }
  EXPECT_FLOAT_EQ(arm_.base_height_mm, d.base_height_mm);
}

TEST_F(Vectors, ForwardKinematics) {
  ASSERT_GT(v_.at("fk").size(), 10u);
  for (const json& c : v_.at("fk")) {
    const Joints q = joints(c.at("q_rad"));
    const Pose p = forward(arm_, q);
    const json& e = c.at("pose");
    EXPECT_NEAR(p.x_mm, e[0].get<double>(), 1e-3);
    EXPECT_NEAR(p.y_mm, e[1].get<double>(), 1e-3);
    EXPECT_NEAR(p.z_mm, e[2].get<double>(), 1e-4);
    EXPECT_NEAR(p.phi_rad, e[3].get<double>(), 1e-5);
    float x[5], y[5];
    joint_points(arm_, q, x, y);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(x[i], c.at("points_mm")[i][0].get<double>(), 1e-3);
      EXPECT_NEAR(y[i], c.at("points_mm")[i][1].get<double>(), 1e-3);
    }
  }
}

TEST_F(Vectors, SampledSolutionsCountsAndTypes) {
  ASSERT_GT(v_.at("ik").size(), 5u);
  static Solution ours[4000];
  for (const json& c : v_.at("ik")) {
    const float x = c.at("xy_mm")[0].get<float>(), y = c.at("xy_mm")[1].get<float>();
    const int k = c.at("k").get<int>();
    const int n = solve_sampled(arm_, x, y, k, ours, 4000);
    ASSERT_GE(n, 0);
    const json& theirs = c.at("solutions");
    // Each side's solution is found on the other, unless it sits on a limit (where float and
    // double may round apart).
    std::vector<bool> used(n, false);
    for (const json& s : theirs) {
      const Joints q = joints(s.at("q_rad"));
      SolutionType t;
      ASSERT_TRUE(parse_type(s.at("type").get<std::string>().c_str(), &t));
      EXPECT_EQ(classify(q), t);
      bool found = false;
      for (int i = 0; i < n && !found; ++i) {
        if (used[i] || fabsf(ours[i].psi_rad - s.at("psi_rad").get<float>()) > 1e-5f) continue;
        if (ours[i].type != t) continue;
        bool same = true;
        for (int j = 0; j < 4; ++j) same = same && fabsf(ours[i].q.rad[j] - q.rad[j]) < 2e-4f;
        if (same) used[i] = found = true;
      }
      EXPECT_TRUE(found || near_limit(arm_, q)) << x << "," << y << " psi " << s.at("psi_rad");
    }
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(used[i] || near_limit(arm_, ours[i].q)) << x << "," << y << " psi " << ours[i].psi_rad;
    }
    int counts[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i) counts[(int)ours[i].type]++;
    for (int t = 0; t < 4; ++t)
      EXPECT_EQ(counts[t], c.at("counts").at(type_name((SolutionType)t)).get<int>())
          << x << "," << y << " " << type_name((SolutionType)t);
  }
}

TEST_F(Vectors, ClosedFormIntervals) {
  for (const json& c : v_.at("ik")) {
    const float x = c.at("xy_mm")[0].get<float>(), y = c.at("xy_mm")[1].get<float>();
    PsiIntervals iv;
    const IkStatus s = feasible_psi(arm_, x, y, &iv);
    int total = 0;
    for (int t = 0; t < 4; ++t) {
      const json& e = c.at("psi_intervals").at(type_name((SolutionType)t));
      ASSERT_EQ((int)iv.count[t], (int)e.size()) << x << "," << y << " " << type_name((SolutionType)t);
      for (int i = 0; i < iv.count[t]; ++i) {
        EXPECT_NEAR(iv.items[t][i].from_rad, e[i][0].get<double>(), 3e-5) << x << "," << y;
        EXPECT_NEAR(iv.items[t][i].to_rad, e[i][1].get<double>(), 3e-5) << x << "," << y;
      }
      total += iv.count[t];
    }
    EXPECT_EQ(s == IkStatus::Ok, total > 0);
  }
}

TEST_F(Vectors, JacobianAndManipulability) {
  ASSERT_GT(v_.at("jacobian").size(), 3u);
  for (const json& c : v_.at("jacobian")) {
    const Joints q = joints(c.at("q_rad"));
    float j[3][kJointCount];
    jacobian(arm_, q, j);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(j[r][k], c.at("J")[r][k].get<double>(), 1e-3);
    EXPECT_NEAR(manipulability(arm_, q), c.at("w").get<double>(), 0.05);
  }
}
