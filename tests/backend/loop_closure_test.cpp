// Loop-closure verification on the simulated office: keyframes at the true poses of one
// drive, the newest one's estimate pushed off by drift; LoopCloser must find the old
// keyframes of the same place and measure the true relative pose through the drift.
#include "backend/loop_closure.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "tests/backend/simulated_keyframes.h"

namespace hslam::backend {
namespace {

constexpr double kDegree = M_PI / 180.0;

// How far `closure` is from the true relative pose `expected` (in the candidate's frame),
// along what it claims: a corridor closure says nothing along its corridor.
Pose2 ClosureError(const LoopClosure& closure, const Pose2& expected) {
  Eigen::Vector2d d = closure.edge.T_from_to.translation() - expected.translation();
  if (closure.corridor) d -= closure.along * closure.along.dot(d);
  return Pose2(d.x(), d.y(), WrapAngle(closure.edge.T_from_to.yaw - expected.yaw));
}

// The standard deviation of `closure`'s edge along direction u of the candidate's frame.
double SigmaAlong(const LoopClosure& closure, const Eigen::Vector2d& u) {
  const Eigen::Matrix3d covariance = closure.edge.information.inverse();
  return std::sqrt(u.dot(covariance.topLeftCorner<2, 2>() * u));
}

TEST(LoopCloserTest, MeasuresTheTrueRelativePoseThroughMetresOfDrift) {
  std::vector<Keyframe> all;
  std::vector<Pose2> truth;
  OfficeKeyframes(&all, &truth);
  ASSERT_GT(all.size(), 100u);
  LoopCloser closer;
  int keyframes_with_closures = 0, closures = 0, correct = 0, near_misses = 0, tried = 0;
  // Every 10th keyframe that returns to a place seen more than 20 m of path before.
  for (std::size_t k = 40; k < all.size(); k += 10) {
    bool revisit = false;
    for (std::size_t j = 0; j < k; ++j)
      revisit = revisit || (all[k].travelled_m - all[j].travelled_m > 20.0 &&
                            (truth[j].translation() - truth[k].translation()).norm() < 1.0);
    if (!revisit) continue;
    ++tried;
    const std::vector<Keyframe> keyframes(all.begin(), all.begin() + k + 1);
    std::vector<Pose2> estimate(truth.begin(), truth.begin() + k + 1);
    // Drift: the newest keyframe's estimate 1.2 m and 6 degrees off.
    estimate.back() = estimate.back() * Pose2(0.9, -0.8, 6.0 * kDegree);
    const std::vector<LoopClosure> found = closer.Find(keyframes, estimate, static_cast<int>(k),
                                                       /*travelled_since_closure_m=*/100.0);
    keyframes_with_closures += found.empty() ? 0 : 1;
    for (const LoopClosure& closure : found) {
      ++closures;
      EXPECT_EQ(closure.edge.to, static_cast<int>(k));
      EXPECT_EQ(closure.edge.kind, PoseGraphEdge::kLoop);
      const Pose2 expected = truth[closure.edge.from].Inverse() * truth[k];
      const Pose2 error = ClosureError(closure, expected);
      const bool right = error.Norm() < 0.05 && std::abs(error.yaw) < 0.5 * kDegree;
      if (closure.corridor) {
        EXPECT_GT(SigmaAlong(closure, closure.along), 0.5);
      }
      correct += right ? 1 : 0;
      if (!right && error.Norm() <= 0.5) {
        ++near_misses;
        std::printf(
            "keyframe %zu to %d: off by %.3f m, %.4f rad: neither right nor a distinct "
            "look-alike\n",
            k, closure.edge.from, error.Norm(), error.yaw);
      }
      EXPECT_TRUE(closure.edge.information.allFinite());
      EXPECT_GT(closure.edge.information.determinant(), 0.0);
    }
  }
  ASSERT_GT(tried, 5);
  // Most closures are right to 5 cm and 0.5 degrees; the others are look-alikes (the
  // twin rooms, the corridor) metres away, which the back end's consistency check must
  // catch (BackEndTest), but for at most one near miss (here 170 -> 125, 0.14 m off,
  // score 0.675: the scan fits its true place hardly better than the shifted one, and with
  // the drift window the look-alike it chose before lies out of reach).
  std::printf("%d revisits tried, %d with closures, %d closures, %d right\n", tried,
              keyframes_with_closures, closures, correct);
  EXPECT_GE(correct, 4);
  EXPECT_LE(near_misses, 1);
  EXPECT_GE(2 * correct, closures);
  EXPECT_GE(2 * keyframes_with_closures, tried);
  EXPECT_EQ(closer.stats().found, closures);
  EXPECT_GE(closer.stats().candidates, closer.stats().matched);
}

TEST(LoopCloserTest, ConsecutiveKeyframesShareSubmaps) {
  std::vector<Keyframe> all;
  std::vector<Pose2> truth;
  OfficeKeyframes(&all, &truth);
  struct Outcome {
    LoopClosureStats stats;
    int right = 0;
  };
  // Every keyframe of the drive in turn, at the true poses.
  const auto run = [&](int stride) {
    LoopClosureOptions options;
    options.submap_stride = stride;
    LoopCloser closer(options);
    Outcome outcome;
    for (int k = 1; k < static_cast<int>(all.size()); ++k) {
      const std::vector<Keyframe> keyframes(all.begin(), all.begin() + k + 1);
      const std::vector<Pose2> poses(truth.begin(), truth.begin() + k + 1);
      for (const LoopClosure& closure : closer.Find(keyframes, poses, k, 0.0)) {
        EXPECT_EQ(closure.edge.from % stride, 0) << closure.edge.from;
        const Pose2 error = ClosureError(closure, truth[closure.edge.from].Inverse() * truth[k]);
        outcome.right += error.Norm() < 0.05 && std::abs(error.yaw) < 0.5 * kDegree ? 1 : 0;
      }
    }
    outcome.stats = closer.stats();
    return outcome;
  };
  const Outcome shared = run(4);
  const Outcome own = run(1);
  std::printf("stride 4: %lld candidates, %lld submaps, %d right; stride 1: %lld, %lld, %d\n",
              static_cast<long long>(shared.stats.candidates),
              static_cast<long long>(shared.stats.submaps_built), shared.right,
              static_cast<long long>(own.stats.candidates),
              static_cast<long long>(own.stats.submaps_built), own.right);
  // Neighbouring keyframes reuse the cached submaps (a third as many built here) and
  // nearly as many closures come out right (16 of 19 here: a keyframe up to two keyframes
  // off the submap's centre sees less of it).
  EXPECT_LT(shared.stats.submaps_built, 0.5 * own.stats.submaps_built);
  EXPECT_GT(own.right, 15);
  EXPECT_GE(shared.right, 0.8 * own.right);
}

TEST(LoopCloserTest, MatchingBackRefusesCorridorLookAlikes) {
  // Along a corridor the keyframes 6-8 m back are candidates too (the wide search's
  // radius); a door or two is all that tells the true offset from a look-alike one. The
  // office test above has the check on too: it keeps the right closures there.
  std::vector<Keyframe> all;
  std::vector<Pose2> truth;
  DriveKeyframes(CorridorLoopDrive(), &all, &truth);
  ASSERT_GT(all.size(), 250u);
  struct Outcome {
    int right = 0, wrong = 0;
    LoopClosureStats stats;
  };
  // The drift window, its prior and the overlap condition keep the search from those
  // look-alikes on their own; `bare` switches them off to test the match back alone.
  const auto run = [&](double tolerance_m, bool bare) {
    LoopClosureOptions options;
    options.two_way_tolerance_m = tolerance_m;
    if (bare) {
      options.drift_m = options.drift_rad = 100.0;
      options.drift_prior_score = 0.0;
      options.min_overlap = 0.0;
      options.ridge_score = 0.0;
    }
    LoopCloser closer(options);
    Outcome outcome;
    for (int k = 20; k < static_cast<int>(all.size()); k += 3) {
      const std::vector<Keyframe> keyframes(all.begin(), all.begin() + k + 1);
      std::vector<Pose2> estimate(truth.begin(), truth.begin() + k + 1);
      // Drift: the newest keyframe's estimate 0.6 m ahead along the corridor.
      estimate.back() = estimate.back() * Pose2(0.6, 0.0, 0.0);
      for (const LoopClosure& closure : closer.Find(keyframes, estimate, k, 100.0, true)) {
        const Pose2 error =
            (truth[closure.edge.from].Inverse() * truth[k]).Inverse() * closure.edge.T_from_to;
        outcome.right += error.Norm() < 0.05 && std::abs(error.yaw) < 0.5 * kDegree ? 1 : 0;
        outcome.wrong += error.Norm() > 0.3 ? 1 : 0;
      }
    }
    outcome.stats = closer.stats();
    return outcome;
  };
  const double tolerance = LoopClosureOptions().two_way_tolerance_m;
  const Outcome checked = run(tolerance, true);
  const Outcome unchecked = run(0.0, true);
  const Outcome defaults = run(tolerance, false);
  std::printf(
      "matched back: %d right, %d wrong (%lld checked, %lld refused); not: %d, %d; "
      "defaults: %d, %d (%lld skipped for little overlap)\n",
      checked.right, checked.wrong, static_cast<long long>(checked.stats.two_way_checks),
      static_cast<long long>(checked.stats.refused_two_way), unchecked.right, unchecked.wrong,
      defaults.right, defaults.wrong, static_cast<long long>(defaults.stats.little_overlap));
  // Unchecked, the wide search snaps nearly every keyframe 6-8 m ahead back towards the
  // candidate (82 of 82 closures wrong here: ahead, the scan reaches past the submap's
  // coverage, and unknown cells score lowest); matched back, 15 of them are left.
  EXPECT_GT(unchecked.wrong, 40);
  EXPECT_LT(4 * checked.wrong, unchecked.wrong);
  EXPECT_EQ(unchecked.stats.two_way_checks, 0);
  EXPECT_EQ(checked.stats.found + checked.stats.refused_two_way, unchecked.stats.found);
  // With the defaults (0 of the 82 here) a fifth of those candidates are not searched, as
  // the scan sees mostly what their submaps never saw, and the drift window keeps the
  // others from the look-alikes metres away.
  EXPECT_LT(4 * defaults.wrong, checked.wrong);
  EXPECT_GT(defaults.stats.little_overlap, 10);
}

// The lap's end of the corridor loop, 0.6 m ahead, 0.3 m aside and 2 degrees off: its scan
// fits the first keyframes' submap wherever along the corridor (within 0.05 of the best
// score over metres), and the submap's coverage, which ends at the first keyframe, pulls
// the best pose forward. The ridge test makes it a corridor closure: right across the
// corridor and in heading, the estimate's along it, with a wide variance there.
TEST(LoopCloserTest, ALapEndingInACorridorClosesAcrossIt) {
  std::vector<Keyframe> all;
  std::vector<Pose2> truth;
  DriveKeyframes(CorridorLoopDrive(), &all, &truth);
  const int k = static_cast<int>(all.size()) - 1;
  ASSERT_LT((truth[k].translation() - truth[0].translation()).norm(), 1.0);
  std::vector<Pose2> estimate = truth;
  estimate[k] = truth[k] * Pose2(0.6, 0.3, 2.0 * kDegree);
  const auto find = [&](const LoopClosureOptions& options, LoopClosureStats* stats) {
    LoopCloser closer(options);
    const std::vector<LoopClosure> found = closer.Find(all, estimate, k, 180.0, true);
    *stats = closer.stats();
    return found;
  };
  LoopClosureStats stats;
  int right = 0;
  for (const LoopClosure& closure : find(LoopClosureOptions{}, &stats)) {
    const Pose2 expected = truth[closure.edge.from].Inverse() * truth[k];
    const Pose2 error = ClosureError(closure, expected);
    EXPECT_TRUE(closure.corridor);
    // The corridor runs along x.
    EXPECT_GT(std::abs(closure.along.x()), 0.9);
    EXPECT_LT(error.Norm(), 0.05);
    EXPECT_LT(std::abs(error.yaw), 0.5 * kDegree);
    EXPECT_GT(SigmaAlong(closure, closure.along), 1.0);
    right += error.Norm() < 0.05 && closure.edge.from <= 6 ? 1 : 0;
  }
  EXPECT_GE(right, 1);
  EXPECT_EQ(stats.corridor, stats.found);
  // Without the ridge test no closure with the start is right.
  LoopClosureOptions no_ridge;
  no_ridge.ridge_score = 0.0;
  for (const LoopClosure& closure : find(no_ridge, &stats)) {
    const Pose2 expected = truth[closure.edge.from].Inverse() * truth[k];
    EXPECT_FALSE(closure.corridor);
    EXPECT_GT(ClosureError(closure, expected).Norm(), 0.05);
  }
}

TEST(LoopCloserTest, FindsNothingWithoutAnOldKeyframeNearby) {
  std::vector<Keyframe> all;
  std::vector<Pose2> truth;
  OfficeKeyframes(&all, &truth);
  LoopCloser closer;
  // The first keyframes: every earlier one is too recent to be a loop.
  const std::vector<Keyframe> keyframes(all.begin(), all.begin() + 8);
  const std::vector<Pose2> poses(truth.begin(), truth.begin() + 8);
  EXPECT_TRUE(closer.Find(keyframes, poses, 7, 100.0).empty());
  EXPECT_EQ(closer.stats().candidates, 0);
}

TEST(LoopCloserTest, SearchRadiusGrowsWithTravelUpToItsLimit) {
  LoopCloser closer;
  const LoopClosureOptions& o = closer.options();
  EXPECT_DOUBLE_EQ(closer.SearchRadius(0.0), o.search_radius_m);
  EXPECT_GT(closer.SearchRadius(10.0), closer.SearchRadius(0.0));
  EXPECT_DOUBLE_EQ(closer.SearchRadius(1e6), o.max_search_radius_m);
}

TEST(LoopClosureOptionsTest, InvalidOptionsNameTheField) {
  LoopClosureOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.max_search_radius_m = 0.5;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("radius"), std::string::npos) << why;
  options = LoopClosureOptions();
  options.wide_search.min_score = 2.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("wide_search"), std::string::npos) << why;
}

}  // namespace
}  // namespace hslam::backend
