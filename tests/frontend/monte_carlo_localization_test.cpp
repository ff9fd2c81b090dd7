#include "frontend/monte_carlo_localization.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/builtin_worlds.h"
#include "core/odometry_interpolation.h"
#include "core/simulator.h"

namespace hslam::frontend {
namespace {

constexpr double kDegree = M_PI / 180.0;

// A simulated office run (default +10 % left-wheel error) and its world as the known map,
// as parallel per-scan vectors that tests may splice.
struct OfficeRun {
  mapping::MapImage map;
  std::vector<LaserScan> scans;
  std::vector<Pose2> odometry;
  std::vector<Pose2> truth;
};

OfficeRun SimulateOffice(std::uint64_t seed) {
  BuiltinWorld world;
  EXPECT_TRUE(MakeBuiltinWorld("office", &world).ok());
  SimulatorOptions options;
  options.seed = seed;
  SimulationResult run;
  EXPECT_TRUE(Simulate(world, options, &run).ok());
  OfficeRun office;
  office.map.image = run.world.ToMapServerImage();
  office.map.resolution_m = run.world.resolution_m();
  office.map.origin = Pose2(run.world.origin().x(), run.world.origin().y(), 0.0);
  office.scans = run.log.scans;
  for (const StampedPose& odometry : OdometryAtScans(run.log))
    office.odometry.push_back(odometry.pose);
  for (const StampedPose& truth : run.groundtruth) office.truth.push_back(truth.pose);
  EXPECT_EQ(office.odometry.size(), office.scans.size());
  EXPECT_EQ(office.truth.size(), office.scans.size());
  return office;
}

// The run from scan `first` on, the localizer already started.
std::vector<Pose2> Localize(const OfficeRun& office, MonteCarloLocalization* mcl, int first = 0) {
  std::vector<Pose2> poses;
  for (size_t k = first; k < office.scans.size(); ++k)
    poses.push_back(mcl->Process(office.scans[k], office.odometry[k]));
  return poses;
}

struct Errors {
  double mean_m = 0.0;
  double max_m = 0.0;
  double mean_yaw_rad = 0.0;
};

// Errors of poses[k] against truth[first + k], over k in [from, poses.size()).
Errors ErrorsOver(const OfficeRun& office, const std::vector<Pose2>& poses, int from,
                  int first = 0) {
  Errors e;
  int count = 0;
  for (int k = from; k < static_cast<int>(poses.size()); ++k) {
    const Pose2& truth = office.truth[first + k];
    const double d = std::hypot(poses[k].x - truth.x, poses[k].y - truth.y);
    e.mean_m += d;
    e.max_m = std::max(e.max_m, d);
    e.mean_yaw_rad += std::abs(WrapAngle(poses[k].yaw - truth.yaw));
    ++count;
  }
  EXPECT_GT(count, 0);
  if (count > 0) {
    e.mean_m /= count;
    e.mean_yaw_rad /= count;
  }
  return e;
}

// The first scan from which the estimate stays within 0.1 m of the truth for 5 s (50
// scans), or -1.
int RecoveryScan(const OfficeRun& office, const std::vector<Pose2>& poses, int from) {
  int streak = 0;
  for (int k = from; k < static_cast<int>(poses.size()); ++k) {
    const double d = std::hypot(poses[k].x - office.truth[k].x, poses[k].y - office.truth[k].y);
    streak = d < 0.1 ? streak + 1 : 0;
    if (streak == 50) return k - 49;
  }
  return -1;
}

TEST(MonteCarloLocalizationTest, TracksTheOfficeRunDespiteTheWheelError) {
  const OfficeRun office = SimulateOffice(1);
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> poses = Localize(office, &mcl);
  ASSERT_EQ(poses.size(), office.scans.size());
  // The task's bar is 5 cm; the filter does ~1 cm while the odometry drifts metres.
  const Errors e = ErrorsOver(office, poses, 50);
  EXPECT_LE(e.mean_m, 0.05);
  EXPECT_LE(e.max_m, 0.15);
  EXPECT_LE(e.mean_yaw_rad, 1.0 * kDegree);
  EXPECT_GT(ErrorsOver(office, office.odometry, 50).mean_m, 2.0);
  EXPECT_TRUE(mcl.ever_converged());
  EXPECT_TRUE(mcl.converged());
  EXPECT_EQ(mcl.stats().scans, static_cast<int>(office.scans.size()));
  EXPECT_EQ(mcl.stats().relocalizations, 0);
  // Updates every 0.1 m / 0.05 rad, not every scan.
  EXPECT_LT(mcl.stats().updates, static_cast<int>(office.scans.size()) * 2 / 3);
  EXPECT_GT(mcl.stats().updates, 1000);
}

TEST(MonteCarloLocalizationTest, CalibratesTheWheelErrorWhileTracking) {
  // The simulated +10 % left wheel over a 0.4 m base: distances read 1.05 x long, turns
  // 1.05 x large, and straight runs turn by -0.25 rad per true metre. The calibration
  // d' = s d, dtheta' = k dtheta + c d undoes that with s = k = 1 / 1.05 and
  // c = 0.25 k / 1.05 rad per metre read.
  const OfficeRun office = SimulateOffice(1);
  const auto run = [&office](bool calibrate, MonteCarloLocalizationStats* stats) {
    MonteCarloLocalizationOptions options;
    options.calibration.enabled = calibrate;
    MonteCarloLocalization mcl(office.map, options);
    mcl.StartTracking(office.truth[0]);
    const std::vector<Pose2> poses = Localize(office, &mcl);
    *stats = mcl.stats();
    return ErrorsOver(office, poses, 50);
  };
  MonteCarloLocalizationStats calibrated, raw;
  const Errors with = run(true, &calibrated);
  const Errors without = run(false, &raw);
  const double s = 1.0 / 1.05;
  EXPECT_NEAR(calibrated.odometry_scale, s, 0.01);
  EXPECT_NEAR(calibrated.odometry_turn_gain, s, 0.02);
  EXPECT_NEAR(calibrated.odometry_turn_per_metre, 0.25 * s / 1.05, 0.02);
  EXPECT_GT(calibrated.calibration_samples, 100);
  EXPECT_EQ(calibrated.relocalizations, 0);
  // A prediction that knows the bias needs the map less: 0.0068 against 0.0100 m here.
  std::printf("calibrated %.4f m, raw %.4f m\n", with.mean_m, without.mean_m);
  EXPECT_LT(with.mean_m, 0.85 * without.mean_m);
  EXPECT_LE(with.mean_yaw_rad, without.mean_yaw_rad);
  EXPECT_EQ(raw.calibration_samples, 0);
  EXPECT_EQ(raw.odometry_scale, 1.0);
  EXPECT_EQ(raw.odometry_turn_per_metre, 0.0);
}

TEST(MonteCarloLocalizationTest, TracksFromAnOffsetInitialPose) {
  const OfficeRun office = SimulateOffice(2);
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0] * Pose2(0.3, -0.25, 0.15));
  const std::vector<Pose2> poses = Localize(office, &mcl);
  EXPECT_LE(ErrorsOver(office, poses, 100).mean_m, 0.05);
  EXPECT_EQ(mcl.stats().relocalizations, 0);
}

// Global localization from a uniform start at two places of the route: the corridor's
// west end (whose mirror image, the east end, is the look-alike) and a room.
class MonteCarloGlobalLocalizationTest : public ::testing::TestWithParam<int> {};

TEST_P(MonteCarloGlobalLocalizationTest, ConvergesToTheTruePose) {
  const OfficeRun office = SimulateOffice(3);
  const int first = GetParam();
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartGlobal();
  EXPECT_TRUE(mcl.global_phase());
  EXPECT_EQ(mcl.particles()->size(), mcl.options().global_particles);
  const std::vector<Pose2> poses = Localize(office, &mcl, first);
  ASSERT_TRUE(mcl.ever_converged());
  const double convergence_s = mcl.first_converged_time_s() - office.scans[first].time_s;
  EXPECT_GT(convergence_s, 0.0);
  EXPECT_LT(convergence_s, 15.0);
  EXPECT_FALSE(mcl.global_phase());
  EXPECT_EQ(mcl.particles()->size(), mcl.options().particles);
  EXPECT_TRUE(mcl.converged());
  EXPECT_EQ(mcl.stats().relocalizations, 0);
  const Errors e = ErrorsOver(office, poses, mcl.first_converged_scan(), first);
  EXPECT_LE(e.mean_m, 0.10) << "converged after " << convergence_s << " s";
  EXPECT_LE(e.mean_yaw_rad, 2.0 * kDegree);
}

INSTANTIATE_TEST_SUITE_P(StartScans, MonteCarloGlobalLocalizationTest, ::testing::Values(0, 1800));

TEST(MonteCarloLocalizationTest, RecoversFromKidnapping) {
  // At scan 1000 the robot is carried to where it was at scan 2000; its odometry goes on
  // smoothly, as if nothing had happened.
  const OfficeRun run = SimulateOffice(4);
  constexpr int kKidnap = 1000, kLanding = 2000;
  OfficeRun office;
  office.map = run.map;
  for (int k = 0; k < static_cast<int>(run.scans.size()); ++k) {
    if (k >= kKidnap && k < kLanding) continue;
    office.scans.push_back(run.scans[k]);
    office.truth.push_back(run.truth[k]);
    office.odometry.push_back(k < kLanding
                                  ? run.odometry[k]
                                  : run.odometry[kKidnap - 1] *
                                        Between(run.odometry[kLanding - 1], run.odometry[k]));
  }
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> poses = Localize(office, &mcl);
  for (const Pose2& pose : poses)
    ASSERT_TRUE(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw));
  const Errors before = [&] {
    const std::vector<Pose2> head(poses.begin(), poses.begin() + kKidnap);
    return ErrorsOver(office, head, 50);
  }();
  EXPECT_LE(before.mean_m, 0.05);
  EXPECT_GT(std::hypot(poses[kKidnap].x - office.truth[kKidnap].x,
                       poses[kKidnap].y - office.truth[kKidnap].y),
            5.0);  // the kidnapping is real
  EXPECT_GE(mcl.stats().relocalizations, 1);
  EXPECT_GE(mcl.stats().search_switches, 1);  // the search found the robot and took over
  const int recovered = RecoveryScan(office, poses, kKidnap);
  ASSERT_GE(recovered, 0) << "never recovered";
  std::printf("kidnapped: back within 0.1 m %.1f s later\n", (recovered - kKidnap) / 10.0);
  EXPECT_LT(recovered - kKidnap, 300) << "recovered after " << (recovered - kKidnap) / 10.0 << " s";
  EXPECT_LE(ErrorsOver(office, poses, recovered).mean_m, 0.05);
  EXPECT_TRUE(mcl.converged());
}

TEST(MonteCarloLocalizationTest, KeepsItsTrackWhereTheMapNoLongerFits) {
  // 20 s (200 scans) in which three beams of four end 0.3-1.5 m from the laser (a crowd,
  // furniture the map does not have): the true place fits far worse than it did, for long
  // enough to call the robot lost, yet it is still the best place there is. The search
  // that starts must not take over, and the estimate must not leave the robot.
  OfficeRun office = SimulateOffice(8);
  constexpr int kFrom = 1200, kTo = 1400;
  // Uniform draws from the generator's top 53 bits: the same on every standard library.
  std::mt19937_64 rng(3);
  const auto unit = [&rng] { return static_cast<double>(rng() >> 11) / 9007199254740992.0; };
  for (int k = kFrom; k < kTo; ++k)
    for (float& range : office.scans[k].ranges_m)
      if (unit() < 0.75) range = static_cast<float>(0.3 + 1.2 * unit());
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> poses = Localize(office, &mcl);
  std::printf("clutter: %d searches, %d took over, %d jumps discarded\n",
              mcl.stats().relocalizations, mcl.stats().search_switches,
              mcl.stats().discarded_jumps);
  EXPECT_GE(mcl.stats().relocalizations, 1);  // it did look lost
  EXPECT_EQ(mcl.stats().search_switches, 0);
  // Random particles on look-alikes were refused (76 updates here). With jump_max_drop
  // infinite, which also lets a search take over however it fits, the estimate leaves the
  // robot: 20.8 m at most, 1.1 m on average.
  EXPECT_GT(mcl.stats().discarded_jumps, 0);
  const Errors e = ErrorsOver(office, poses, 50);
  EXPECT_LE(e.max_m, 0.25);
  EXPECT_LE(e.mean_m, 0.05);
}

TEST(MonteCarloLocalizationTest, BlankScansOnlyMoveTheParticles) {
  // 20 s (200 scans, ~8 m of travel and several turns) without a single hit: the pose
  // goes on by odometry, and tracking resumes (locally or by relocalizing) afterwards.
  OfficeRun office = SimulateOffice(5);
  constexpr int kFrom = 1200, kTo = 1400;
  for (int k = kFrom; k < kTo; ++k)
    for (float& range : office.scans[k].ranges_m) range = office.scans[k].range_max_m;
  for (int k = kTo; k < kTo + 5; ++k)  // and a few scans of invalid readings only
    for (float& range : office.scans[k].ranges_m) range = std::nanf("");
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> poses = Localize(office, &mcl);
  EXPECT_GE(mcl.stats().blank_scans, 70);  // every update of the stretch
  EXPECT_EQ(mcl.stats().collapses, 0);
  for (const Pose2& pose : poses)
    ASSERT_TRUE(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw));
  const int recovered = RecoveryScan(office, poses, kTo);
  ASSERT_GE(recovered, 0) << "never recovered";
  std::printf("blind: back within 0.1 m %.1f s after the blank scans\n", (recovered - kTo) / 10.0);
  EXPECT_LT(recovered - kTo, 300);
  EXPECT_LE(ErrorsOver(office, poses, recovered).mean_m, 0.05);
}

TEST(MonteCarloLocalizationTest, SameSeedSamePosesOtherSeedOtherPoses) {
  const OfficeRun office = SimulateOffice(6);
  OfficeRun short_run = office;
  short_run.scans.resize(600);
  MonteCarloLocalizationOptions options;
  std::vector<std::vector<Pose2>> runs;
  for (const std::uint64_t seed : {7, 7, 8}) {
    options.seed = seed;
    MonteCarloLocalization mcl(office.map, options);
    mcl.StartGlobal();
    runs.push_back(Localize(short_run, &mcl));
  }
  ASSERT_EQ(runs[0].size(), 600u);
  int differing = 0;
  for (size_t k = 0; k < runs[0].size(); ++k) {
    EXPECT_EQ(runs[0][k].x, runs[1][k].x);
    EXPECT_EQ(runs[0][k].yaw, runs[1][k].yaw);
    differing += runs[0][k].x != runs[2][k].x ? 1 : 0;
  }
  EXPECT_GT(differing, 300);
}

TEST(MonteCarloLocalizationTest, RestartingGivesTheSameRun) {
  const OfficeRun office = SimulateOffice(7);
  OfficeRun short_run = office;
  short_run.scans.resize(300);
  MonteCarloLocalization mcl(office.map, {});
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> first = Localize(short_run, &mcl);
  const int updates = mcl.stats().updates;
  mcl.StartTracking(office.truth[0]);
  const std::vector<Pose2> second = Localize(short_run, &mcl);
  EXPECT_EQ(mcl.stats().updates, updates);
  for (size_t k = 0; k < first.size(); ++k) EXPECT_EQ(first[k].x, second[k].x);
}

mapping::MapImage BoxMap(std::uint8_t inside) {
  mapping::MapImage map;
  map.image = cv::Mat(40, 60, CV_8UC1, cv::Scalar(0));
  map.image(cv::Rect(5, 5, 50, 30)).setTo(cv::Scalar(inside));
  return map;
}

TEST(MonteCarloLocalizationTest, UsableMapsNeedFreeAndOccupiedPixels) {
  const MonteCarloLocalizationOptions options;
  std::string why;
  EXPECT_TRUE(MonteCarloLocalization::IsUsableMap(BoxMap(254), options, &why)) << why;
  EXPECT_FALSE(MonteCarloLocalization::IsUsableMap(BoxMap(0), options, &why));
  EXPECT_NE(why.find("no free pixel"), std::string::npos) << why;
  mapping::MapImage all_free = BoxMap(254);
  all_free.image.setTo(cv::Scalar(254));
  EXPECT_FALSE(MonteCarloLocalization::IsUsableMap(all_free, options, &why));
  EXPECT_NE(why.find("no occupied pixel"), std::string::npos) << why;
  EXPECT_FALSE(MonteCarloLocalization::IsUsableMap(mapping::MapImage{}, options, &why));
  mapping::MapImage bad_resolution = BoxMap(254);
  bad_resolution.resolution_m = 0.0;
  EXPECT_FALSE(MonteCarloLocalization::IsUsableMap(bad_resolution, options, &why));
}

TEST(MonteCarloLocalizationTest, GlobalParticlesLieOnFreePixels) {
  const mapping::MapImage map = BoxMap(254);  // free: x in [0.25, 2.75), y in [0.25, 1.75)
  MonteCarloLocalizationOptions options;
  options.global_particles = 2000;
  MonteCarloLocalization mcl(map, options);
  mcl.StartGlobal();
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9, min_yaw = 1e9, max_yaw = -1e9;
  for (const Particle& p : mcl.particles()->particles()) {
    min_x = std::min(min_x, p.pose.x);
    max_x = std::max(max_x, p.pose.x);
    min_y = std::min(min_y, p.pose.y);
    max_y = std::max(max_y, p.pose.y);
    min_yaw = std::min(min_yaw, p.pose.yaw);
    max_yaw = std::max(max_yaw, p.pose.yaw);
  }
  EXPECT_GE(min_x, 0.25);
  EXPECT_LT(max_x, 2.75);
  EXPECT_GE(min_y, 0.25);
  EXPECT_LT(max_y, 1.75);
  EXPECT_LT(min_x, 0.35);  // and they fill the room
  EXPECT_GT(max_x, 2.65);
  EXPECT_LT(min_yaw, -3.0);
  EXPECT_GT(max_yaw, 3.0);
}

TEST(MonteCarloLocalizationTest, OptionsAreValidated) {
  MonteCarloLocalizationOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.particles = 0;
  EXPECT_FALSE(options.IsValid(&why));
  options = {};
  options.alpha_slow = 0.5;
  options.alpha_fast = 0.1;
  EXPECT_FALSE(options.IsValid(&why));
  options = {};
  options.likelihood.beam_stride = 0;
  EXPECT_FALSE(options.IsValid(&why));
  options = {};
  options.hit_extension_cells = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  options = {};
  options.calibration_sample_m = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("calibration_sample"), std::string::npos) << why;
  options = {};
  options.calibration.max_scale_error = -0.1;
  EXPECT_FALSE(options.IsValid(&why));
}

}  // namespace
}  // namespace hslam::frontend
