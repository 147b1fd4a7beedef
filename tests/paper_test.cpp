// The seed paper's published numbers (section 5) — an oracle independent of geardyn.
#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/modal.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/units.hpp"

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;

constexpr double kPaperFreqRel = 1e-8;  // the printed frequencies have 9-10 digits
constexpr double kPaperShapeAbs = 5e-7;  // the printed modal matrix has ~7 digits
constexpr double kPublishedRel = 1e-6;   // paper-reproduction.md quotes 9 digits

TEST(Paper, AsComputedReproducesThePublishedFrequencies) {
  // The paper prints sqrt(eig(M⁻¹K)) with K in N·mm/rad and J in kg·mm²: f_paper = f_Hz·2π/√1000.
  const ModalAnalysis a = analyze_modes(load_model_file(kData + "/paper2022_as_computed.toml"));
  ASSERT_EQ(a.rigid_count, 1u);
  EXPECT_EQ(a.frequency_hz[0], 0.0);  // printed as 0.000807684: round-off of a rigid-body mode
  const double printed[] = {30.42935750, 66.93996166, 1652.198669};
  for (int j = 0; j < 3; ++j) {
    const double f = a.frequency_hz[j + 1] * 2 * kPi / std::sqrt(1000.0);
    EXPECT_NEAR(f, printed[j], kPaperFreqRel * printed[j]) << "mode " << j + 2;
  }
}

TEST(Paper, AsComputedReproducesThePrintedModalMatrix) {
  // Columns in the paper's order f1..f4 (1652, 66.9, 30.4 Hz-paper, rigid); rows motor, pinion, wheel, load.
  const double printed[4][4] = {{0.0003476, -0.2299637, -0.9988369, 0.6249324},
                                {-0.9997741, 0.8561547, -0.02401082, 0.6249324},
                                {0.0212512, 0.4543013, -0.01107430, 0.3308465},
                                {-0.5656e-5, -0.0878973, 0.04031868, 0.3308465}};
  const ModalAnalysis a = analyze_modes(load_model_file(kData + "/paper2022_as_computed.toml"));
  const int ours[4] = {3, 2, 1, 0};  // paper column c is our mode ours[c] (ascending frequency)
  for (int c = 0; c < 4; ++c) {
    const Eigen::VectorXd s = a.shapes.col(ours[c]);
    const double sign = (s[0] * printed[0][c] + s[1] * printed[1][c] + s[2] * printed[2][c] + s[3] * printed[3][c]) < 0 ? -1 : 1;
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(sign * s[r], printed[r][c], kPaperShapeAbs) << "row " << r << " col " << c;
  }
}

TEST(Paper, AsPublishedFrequencies) {
  const ModalAnalysis a = analyze_modes(load_model_file(kData + "/paper2022.toml"));
  EXPECT_EQ(a.frequency_hz[0], 0.0);
  EXPECT_NEAR(a.frequency_hz[1], 123.033580, kPublishedRel * 123.0);
  EXPECT_NEAR(a.frequency_hz[2], 204.738003, kPublishedRel * 204.7);
  EXPECT_NEAR(a.frequency_hz[3], 8315.70734, kPublishedRel * 8315.7);
}

TEST(Paper, AsPublishedElementValues) {
  // paper-reproduction.md: K1 = 763.725101, K2 = 6921.799286 N·m/rad, Ka1 = 3.74844898504e8 N/m,
  // C1 = 0.00301636636, C2 = 0.0822748885 N·m·s/rad, Ca1 = 1436.9434 N·s/m.
  const Model m = load_model_file(kData + "/paper2022.toml");
  EXPECT_NEAR(m.shafts[0].stiffness, 763.725101, 1e-6);
  EXPECT_NEAR(m.shafts[1].stiffness, 6921.799286, 1e-6);
  EXPECT_NEAR(m.meshes[0].stiffness, 3.74844898504e8, 1.0);
  EXPECT_NEAR(m.shafts[0].damping, 0.00301636636, 1e-11);
  EXPECT_NEAR(m.shafts[1].damping, 0.0822748885, 1e-10);
  EXPECT_NEAR(m.meshes[0].damping, 1436.9434, 1e-4);
  EXPECT_NEAR(m.meshes[0].base_radius_pinion, 0.0253717008, 1e-10);  // 18·3 mm·cos20°/2
}

TEST(Paper, RoadLoadDampsTheRigidModeButNotItsFrequency) {
  const Model m = load_model_file(kData + "/paper2022_road_load.toml");
  ASSERT_EQ(m.grounds.size(), 1u);
  const ModalAnalysis a = analyze_modes(m);
  EXPECT_EQ(a.rigid_count, 1u);
  EXPECT_GT(a.modal_damping(0, 0), 0.0);
}

}  // namespace
}  // namespace geardyn
