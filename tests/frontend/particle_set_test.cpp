#include "frontend/particle_set.h"

#include <gtest/gtest.h>
#include <pthread.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <vector>

namespace hslam::frontend {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ParticleSetOptions WithCount(int count) {
  ParticleSetOptions options;
  options.count = count;
  return options;
}

// Puts particle k at x = k (so copies can be traced) with linear weight weights[k].
void SetTaggedWeights(ParticleSet* set, const std::vector<double>& weights) {
  set->Initialize(Pose2(), 0.0);
  for (int k = 0; k < set->size(); ++k) {
    set->AppendToTrajectory(k, Pose2(k, 0.0, 0.0), 1.0, 0);
    set->AddLogWeight(k, std::log(weights[k]));  // log(0) = -inf
  }
}

// How many particles descend from each tagged particle (by x).
std::vector<int> CopyCounts(const ParticleSet& set) {
  std::vector<int> counts(set.size(), 0);
  for (const Particle& p : set.particles()) ++counts[static_cast<int>(std::lround(p.pose.x))];
  return counts;
}

TEST(ParticleSetTest, NormalizeKeepsRatiosOfHugeNegativeLogWeights) {
  ParticleSet set(WithCount(3));
  set.Initialize(Pose2(), 0.0);
  // Linear weights 2 : 1 : 0 scaled by exp(-1e5), far below the smallest double.
  set.AddLogWeight(0, -1e5);
  set.AddLogWeight(1, -1e5 - std::log(2.0));
  set.AddLogWeight(2, -2e5);
  const NormalizeResult result = set.Normalize();
  EXPECT_FALSE(result.collapsed);
  EXPECT_NEAR(result.log_weight_sum, -1e5 - std::log(3.0) + std::log(1.5), 1e-9);
  const std::vector<double> w = set.Weights();
  EXPECT_NEAR(w[0], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(w[1], 1.0 / 3.0, 1e-12);
  EXPECT_EQ(w[2], 0.0);
  EXPECT_NEAR(set.particle(0).log_weight, std::log(2.0 / 3.0), 1e-9);
  EXPECT_EQ(set.collapse_count(), 0);
  EXPECT_EQ(set.BestIndex(), 0);
}

TEST(ParticleSetTest, WeightsAreNormalisedBeforeNormalizeToo) {
  ParticleSet set(WithCount(2));
  set.Initialize(Pose2(), 0.0);
  set.AddLogWeight(0, -7e4);
  set.AddLogWeight(1, -7e4 + std::log(3.0));
  // The doubles near 7e4 are 1.5e-11 apart, so log(3) is only known to that precision.
  const std::vector<double> w = set.Weights();
  EXPECT_NEAR(w[0], 0.25, 1e-10);
  EXPECT_NEAR(w[1], 0.75, 1e-10);
  EXPECT_EQ(set.BestIndex(), 1);
}

TEST(ParticleSetTest, AllNegativeInfinityCollapsesToUniform) {
  ParticleSet set(WithCount(4));
  set.Initialize(Pose2(), 0.0);
  for (int k = 0; k < 4; ++k) set.AddLogWeight(k, -kInf);
  EXPECT_DOUBLE_EQ(set.EffectiveSampleSize(), 4.0);
  const NormalizeResult result = set.Normalize();
  EXPECT_TRUE(result.collapsed);
  EXPECT_EQ(result.log_weight_sum, -kInf);
  EXPECT_EQ(set.collapse_count(), 1);
  for (const double w : set.Weights()) EXPECT_DOUBLE_EQ(w, 0.25);
  for (const Particle& p : set.particles()) EXPECT_DOUBLE_EQ(p.log_weight, -std::log(4.0));
  EXPECT_FALSE(set.Normalize().collapsed);
  EXPECT_EQ(set.collapse_count(), 1);
}

TEST(ParticleSetTest, NanLogWeightsCountAsZeroOrCollapse) {
  ParticleSet set(WithCount(3));
  set.Initialize(Pose2(), 0.0);
  set.AddLogWeight(0, std::nan(""));
  set.AddLogWeight(1, -5.0);
  set.AddLogWeight(2, -kInf);
  EXPECT_FALSE(set.Normalize().collapsed);
  EXPECT_EQ(set.Weights(), (std::vector<double>{0.0, 1.0, 0.0}));
  EXPECT_EQ(set.BestIndex(), 1);

  set.AddLogWeight(1, std::nan(""));
  EXPECT_TRUE(set.Normalize().collapsed);
  EXPECT_EQ(set.collapse_count(), 1);
  for (const double w : set.Weights()) EXPECT_DOUBLE_EQ(w, 1.0 / 3.0);
}

TEST(ParticleSetTest, EffectiveSampleSize) {
  ParticleSet set(WithCount(4));
  set.Initialize(Pose2(), 0.0);
  EXPECT_DOUBLE_EQ(set.EffectiveSampleSize(), 4.0);
  SetTaggedWeights(&set, {0.6, 0.4, 0.0, 0.0});
  EXPECT_NEAR(set.EffectiveSampleSize(), 1.0 / (0.36 + 0.16), 1e-12);
  SetTaggedWeights(&set, {0.0, 0.0, 1.0, 0.0});
  EXPECT_DOUBLE_EQ(set.EffectiveSampleSize(), 1.0);
  EXPECT_EQ(set.BestIndex(), 2);
  // A dominant but not exclusive weight: N_eff just above 1.
  set.Initialize(Pose2(), 0.0);
  set.AddLogWeight(3, 50.0);
  EXPECT_NEAR(set.EffectiveSampleSize(), 1.0, 1e-12);
}

// Table 4.4's low-variance property: each particle is copied floor(N w) or ceil(N w) times
// (a multinomial resampler fails this), and on average exactly N w times (a fixed or
// biased pointer offset fails this).
TEST(ParticleSetTest, LowVarianceResamplerCopyCounts) {
  const std::vector<double> weights = {0.5, 0.25, 0.25};
  constexpr int kSeeds = 4000;
  std::vector<double> mean(3, 0.0);
  ParticleSet set(WithCount(3));
  for (int seed = 0; seed < kSeeds; ++seed) {
    SetTaggedWeights(&set, weights);
    std::mt19937_64 rng(seed);
    set.Resample(rng);
    const std::vector<int> counts = CopyCounts(set);
    for (int k = 0; k < 3; ++k) {
      const double expected = 3 * weights[k];
      ASSERT_TRUE(counts[k] == std::floor(expected) || counts[k] == std::ceil(expected))
          << "particle " << k << " copied " << counts[k] << " times, seed " << seed;
      mean[k] += counts[k] / static_cast<double>(kSeeds);
    }
  }
  // Bernoulli counts: standard error of the mean <= 0.5 / sqrt(4000) = 0.008.
  EXPECT_NEAR(mean[0], 1.5, 0.03);
  EXPECT_NEAR(mean[1], 0.75, 0.03);
  EXPECT_NEAR(mean[2], 0.75, 0.03);
}

TEST(ParticleSetTest, LowVarianceResamplerCopyCountsRandomWeights) {
  constexpr int kCount = 50;
  constexpr int kSeeds = 300;
  std::mt19937_64 weight_rng(42);
  std::exponential_distribution<double> exponential(1.0);
  std::vector<double> weights(kCount);
  for (double& w : weights) w = exponential(weight_rng);
  weights[7] = 0.0;  // a dead particle is never drawn
  double total = 0.0;
  for (const double w : weights) total += w;
  for (double& w : weights) w /= total;

  std::vector<double> mean(kCount, 0.0);
  ParticleSet set(WithCount(kCount));
  for (int seed = 0; seed < kSeeds; ++seed) {
    SetTaggedWeights(&set, weights);
    std::mt19937_64 rng(1000 + seed);
    set.Resample(rng);
    const std::vector<int> counts = CopyCounts(set);
    for (int k = 0; k < kCount; ++k) {
      const double expected = kCount * weights[k];
      ASSERT_GE(counts[k], std::floor(expected) - 1e-9) << "particle " << k << " seed " << seed;
      ASSERT_LE(counts[k], std::ceil(expected) + 1e-9) << "particle " << k << " seed " << seed;
      mean[k] += counts[k] / static_cast<double>(kSeeds);
    }
  }
  EXPECT_EQ(mean[7], 0.0);
  for (int k = 0; k < kCount; ++k) EXPECT_NEAR(mean[k], kCount * weights[k], 0.1) << k;
}

TEST(ParticleSetTest, ResamplesOnlyBelowThreshold) {
  ParticleSet set(WithCount(4));  // threshold 0.5: resample when N_eff < 2
  std::mt19937_64 rng(3);
  SetTaggedWeights(&set, {0.5, 0.3, 0.2, 0.0});  // N_eff = 2.63
  EXPECT_FALSE(set.ResampleIfNeeded(rng));
  EXPECT_EQ(set.resample_count(), 0);
  EXPECT_EQ(CopyCounts(set), (std::vector<int>{1, 1, 1, 1}));
  EXPECT_NEAR(set.Weights()[1], 0.3, 1e-12);

  SetTaggedWeights(&set, {0.6, 0.4, 0.0, 0.0});  // N_eff = 1.92
  EXPECT_TRUE(set.ResampleIfNeeded(rng));
  EXPECT_EQ(set.resample_count(), 1);
  const std::vector<int> counts = CopyCounts(set);
  EXPECT_EQ(counts[2] + counts[3], 0);
  for (const Particle& p : set.particles()) EXPECT_DOUBLE_EQ(p.log_weight, -std::log(4.0));
  EXPECT_DOUBLE_EQ(set.EffectiveSampleSize(), 4.0);
  EXPECT_FALSE(set.ResampleIfNeeded(rng));
  EXPECT_EQ(set.resample_count(), 1);

  ParticleSetOptions never = WithCount(4);
  never.resample_threshold = 0.0;
  ParticleSet lazy(never);
  SetTaggedWeights(&lazy, {1.0, 0.0, 0.0, 0.0});
  EXPECT_FALSE(lazy.ResampleIfNeeded(rng));
}

TEST(ParticleSetTest, SameSeedGivesIdenticalResampling) {
  constexpr int kCount = 50;
  std::mt19937_64 weight_rng(5);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> weights(kCount);
  for (double& w : weights) w = uniform(weight_rng);

  ParticleSet a(WithCount(kCount));
  ParticleSet b(WithCount(kCount));
  std::set<std::vector<int>> distinct_results;
  for (const std::uint64_t seed : {11u, 12u, 13u, 14u}) {
    SetTaggedWeights(&a, weights);
    SetTaggedWeights(&b, weights);
    std::mt19937_64 rng_a(seed);
    std::mt19937_64 rng_b(seed);
    a.Resample(rng_a);
    b.Resample(rng_b);
    EXPECT_EQ(CopyCounts(a), CopyCounts(b));
    for (int k = 0; k < kCount; ++k) EXPECT_EQ(a.particle(k).pose.x, b.particle(k).pose.x);
    EXPECT_EQ(rng_a(), rng_b());
    distinct_results.insert(CopyCounts(a));
  }
  EXPECT_GT(distinct_results.size(), 1u);  // the seed is actually used
}

TEST(ParticleSetTest, HistoryOfResampledParticleSharesItsAncestor) {
  ParticleSet set(WithCount(3));
  set.Initialize(Pose2(1.0, 2.0, 0.1), 10.0, -1);
  for (int k = 0; k < 3; ++k) set.AppendToTrajectory(k, Pose2(k, 5.0, 0.0), 11.0, 0);
  set.AddLogWeight(0, -kInf);
  set.AddLogWeight(1, -kInf);  // particle 2 takes all the weight
  std::mt19937_64 rng(1);
  ASSERT_TRUE(set.ResampleIfNeeded(rng));
  const TrajectoryNode* ancestor = set.particle(0).trajectory.get();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(set.particle(k).trajectory.get(), ancestor);  // pointers copied, not histories
    set.AppendToTrajectory(k, Pose2(0.0, k, 0.5), 12.0, 1);
  }
  for (int k = 0; k < 3; ++k) {
    const std::vector<TrajectoryEntry> history = set.History(k);
    ASSERT_EQ(history.size(), 3u);
    EXPECT_EQ(history[0].pose.x, 1.0);
    EXPECT_EQ(history[0].scan_index, -1);
    EXPECT_EQ(history[0].time_s, 10.0);
    EXPECT_EQ(history[1].pose.x, 2.0);  // the ancestor's pose
    EXPECT_EQ(history[1].scan_index, 0);
    EXPECT_EQ(history[2].pose.y, k);  // its own
    EXPECT_EQ(history[2].scan_index, 1);
    EXPECT_EQ(history[2].time_s, 12.0);
    EXPECT_EQ(set.particle(k).pose.y, k);
    EXPECT_EQ(set.particle(k).trajectory->parent(), ancestor);
  }
  EXPECT_TRUE(ParticleSet(WithCount(1)).History(0).empty());
}

TEST(ParticleSetTest, ResamplingFreesDeadBranchesAndReusesTwoBuffers) {
  ParticleSet set(WithCount(4));
  SetTaggedWeights(&set, {0.0, 1.0, 0.0, 0.0});
  const std::weak_ptr<const TrajectoryNode> dead = set.particle(0).trajectory;
  std::mt19937_64 rng(2);
  set.Resample(rng);
  EXPECT_TRUE(dead.expired());

  std::set<const Particle*> buffers;
  for (int round = 0; round < 10; ++round) {
    SetTaggedWeights(&set, {0.7, 0.1, 0.1, 0.1});
    set.Resample(rng);
    buffers.insert(set.particles().data());
  }
  EXPECT_EQ(buffers.size(), 2u);
  EXPECT_EQ(set.resample_count(), 11);
}

// Builds, walks and frees a 200 000-node trajectory; returns the history length, or -1 if
// it is out of order.
void* BuildWalkAndFreeLongChain(void* result) {
  constexpr int kNodes = 200000;
  long* length = static_cast<long*>(result);
  {
    ParticleSet set(WithCount(2));
    set.Initialize(Pose2(), 0.0, -1);
    for (int s = 0; s < kNodes - 1; ++s) set.AppendToTrajectory(0, Pose2(s, 0.0, 0.0), s, s);
    const std::vector<TrajectoryEntry> history = set.History(0);
    *length = static_cast<long>(history.size());
    for (int s = 1; s < kNodes; ++s)
      if (history[s].scan_index != s - 1) *length = -1;
    set.Initialize(Pose2(), 0.0);  // frees the chain while the set lives
    for (int s = 0; s < kNodes; ++s) set.AppendToTrajectory(1, Pose2(), s, s);
  }  // and with the set
  return nullptr;
}

// 256 KiB of stack: recursive destruction (tens of bytes per node) would overflow it many
// times over, so a regression crashes this test instead of depending on the main stack.
TEST(ParticleSetTest, LongTrajectoryChainNeedsNoStack) {
  pthread_attr_t attributes;
  ASSERT_EQ(pthread_attr_init(&attributes), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attributes, 256 * 1024), 0);
  long length = 0;
  pthread_t thread;
  ASSERT_EQ(pthread_create(&thread, &attributes, &BuildWalkAndFreeLongChain, &length), 0);
  ASSERT_EQ(pthread_join(thread, nullptr), 0);
  pthread_attr_destroy(&attributes);
  EXPECT_EQ(length, 200000);
}

TEST(ParticleSetTest, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(ParticleSetOptions().IsValid(&why));
  EXPECT_EQ(ParticleSetOptions().count, 50);
  EXPECT_EQ(ParticleSetOptions().resample_threshold, 0.5);
  for (const int count : {0, -3, 2000000}) {
    ParticleSetOptions options;
    options.count = count;
    why.clear();
    EXPECT_FALSE(options.IsValid(&why)) << count;
    EXPECT_NE(why.find("count"), std::string::npos);
  }
  for (const double threshold : {-0.1, 1.5, std::nan(""), kInf}) {
    ParticleSetOptions options;
    options.resample_threshold = threshold;
    why.clear();
    EXPECT_FALSE(options.IsValid(&why)) << threshold;
    EXPECT_NE(why.find("resample_threshold"), std::string::npos);
  }
  ParticleSetOptions edge;
  edge.count = 1;
  edge.resample_threshold = 1.0;
  EXPECT_TRUE(edge.IsValid(nullptr));
  EXPECT_DEATH(ParticleSet{WithCount(0)}, "invalid options");
  EXPECT_DEATH(ParticleSet(WithCount(2)).particle(2), "out of");
}

}  // namespace
}  // namespace hslam::frontend
