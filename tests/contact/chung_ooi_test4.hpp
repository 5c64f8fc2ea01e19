#pragma once
// The published benchmark of oblique impacts: Chung & Ooi, "Benchmark tests for verifying discrete
// element modelling codes at particle impact level", Granular Matter 13 (2011) 643, test 4: an
// aluminium-oxide sphere (R = 2.5 mm, E = 380 GPa, nu = 0.23, rho = 4000 kg/m^3, mu = 0.092,
// e = 0.98) hits a rigid plane at 3.9 m/s, without spin, at incident angles 5-85 degrees. Its
// reference curves for aluminium oxide, as digitised for
// the Kratos DEMApplication's tests (applications/DEMApplication/tests/DEM3D_chung_ooi_tests/
// test4_data/paper_data/benchmark4_graph{1,2,3}_ref.dat), with the experiment of Kharaz, Gorham &
// Salman (Powder Technol. 120 (2001) 281) on graph 1. Numbers rounded to 4 digits; the digitised
// angles differ a little between graphs, so each graph keeps its own.
namespace pardem::test::chung_ooi {

struct Point {
  double angle_deg, value;
};

// Tangential coefficient of restitution of the centre, v_t(after) / v_t(before).
constexpr Point kTangentialRestitution[] = {{5.168, 0.9481},  {10.158, 0.6870}, {14.990, 0.6244}, {20.059, 0.6161},
                                            {25.050, 0.6343}, {30.119, 0.6837}, {35.030, 0.7372}, {40.020, 0.7809},
                                            {50.000, 0.8451}, {59.980, 0.8929}, {69.960, 0.9316}, {80.020, 0.9662},
                                            {85.010, 0.9827}};
// Kharaz et al.'s measurements on the same graph.
constexpr Point kTangentialRestitutionExperiment[] = {
    {2.238, 0.7965},  {4.218, 0.7463},  {9.842, 0.6755},  {20.218, 0.5988}, {30.356, 0.6903},
    {39.545, 0.7743}, {49.604, 0.8476}, {71.069, 0.9366}, {79.228, 0.9695}, {85.168, 0.9794}};
// Angular velocity after the impact, rad/s (its sense: the spin friction gives, negative there).
constexpr Point kAngularVelocity[] = {{4.951, -19.27},   {10.079, -213.00}, {14.970, -377.83}, {19.941, -510.55},
                                      {24.911, -599.39}, {29.961, -616.51}, {34.931, -582.26}, {39.980, -544.80},
                                      {50.000, -457.03}, {60.020, -357.49}, {69.961, -246.18}, {80.059, -126.30},
                                      {85.030, -63.15}};
// Rebound angle of the contact patch, degrees: atan(v_ct(after) / v_n(after)), negative when the
// contact point moves backwards after the impact.
constexpr Point kReboundAngle[] = {{4.901, 3.761},   {9.959, -1.556},  {14.935, -5.544}, {19.988, -7.538},
                                   {24.958, -7.538}, {29.922, -3.550}, {34.962, 3.429},  {39.920, 11.571},
                                   {49.834, 29.350}, {59.987, 47.795}, {69.742, 64.577}, {79.822, 78.701},
                                   {84.783, 84.517}};

constexpr double kRadius = 2.5e-3, kYoungs = 3.8e11, kPoisson = 0.23, kDensity = 4000.0, kMu = 0.092;
constexpr double kRestitution = 0.98, kSpeed = 3.9;

}  // namespace pardem::test::chung_ooi
