#include "vos/view/precompute_job.h"

#include <gtest/gtest.h>

#include "vos/core/error.h"
#include "vos/phantom/phantom.h"

namespace vos {
namespace {

using namespace std::chrono_literals;

std::shared_ptr<const Volume> fruit(int size) { return std::make_shared<const Volume>(make_fruit({size, 1, 8})); }

PrecomputeParams params(int cones, int lines) {
  PrecomputeParams p;
  p.iso = 40.5;
  p.cones = cones;
  p.lines_per_cone = lines;
  // The job's logic (stages, cancellation, delivery) is the same for both samplings; paper
  // sampling keeps the runs short in Debug + ASan builds, where profile casts take minutes.
  p.sampling = SamplingMode::Paper;
  return p;
}

TEST(PrecomputeJob, SurfaceFirstThenTheSameModelAsPrecompute) {
  const auto vol = fruit(48);
  PrecomputeJob::Options one_thread;
  one_thread.threads = 1;
  one_thread.nice = 0;
  PrecomputeJob job(vol, one_thread);
  const std::uint64_t run = job.start(params(3, 8));
  ASSERT_TRUE(job.wait(60s));
  const auto st = job.status();
  EXPECT_EQ(st.run, run);
  EXPECT_EQ(st.state, PrecomputeJob::State::Done) << st.error;
  EXPECT_EQ(st.fraction, 1.0);
  const auto surface = job.take_surface();
  const auto model = job.take_model();
  ASSERT_TRUE(surface && model);
  EXPECT_EQ(surface->run, run);
  EXPECT_TRUE(surface->final);
  EXPECT_EQ(surface->mesh.positions, model->mesh.positions);
  EXPECT_EQ(surface->lines.count(), 24);
  const VosModel direct = precompute(*vol, params(3, 8));
  EXPECT_EQ(model->samples.intensity, direct.samples.intensity);
  EXPECT_EQ(model->samples.intensity8, direct.samples.intensity8);
  EXPECT_EQ(model->samples.ray_count, direct.samples.ray_count);
  EXPECT_EQ(model->params.threshold_lo, direct.params.threshold_lo);
  EXPECT_EQ(model->source_hash, direct.source_hash);
  // Delivered once.
  EXPECT_FALSE(job.take_surface());
  EXPECT_FALSE(job.take_model());
}

TEST(PrecomputeJob, NewParametersCancelTheRunningRun) {
  PrecomputeJob job(fruit(80));
  job.start(params(8, 8));
  // Let the first run get going, then replace it.
  for (int i = 0; i < 2000 && job.status().stage != "cast"; ++i) std::this_thread::sleep_for(1ms);
  const std::uint64_t second = job.start(params(2, 4));
  ASSERT_TRUE(job.wait(60s));
  const auto st = job.status();
  EXPECT_EQ(st.run, second);
  EXPECT_EQ(st.state, PrecomputeJob::State::Done) << st.error;
  const auto model = job.take_model();
  ASSERT_TRUE(model);
  EXPECT_EQ(model->lines.count(), 8);  // the second run's, never the first's
  EXPECT_EQ(model->params.cones, 2);
}

TEST(PrecomputeJob, CancelLeavesNoModel) {
  PrecomputeJob job(fruit(80));
  job.start(params(8, 8));
  for (int i = 0; i < 2000 && job.status().stage != "cast"; ++i) std::this_thread::sleep_for(1ms);
  job.cancel();
  ASSERT_TRUE(job.wait(60s));
  const auto st = job.status();
  EXPECT_NE(st.state, PrecomputeJob::State::Done);
  EXPECT_NE(st.state, PrecomputeJob::State::Running);
  EXPECT_FALSE(job.take_model());
}

TEST(PrecomputeJob, BadParametersFailAtOnce) {
  PrecomputeJob job(fruit(32));
  PrecomputeParams p = params(3, 8);
  p.iso = 1e6;  // above the data
  EXPECT_THROW(job.start(p), Error);
  p = params(0, 8);
  EXPECT_THROW(job.start(p), Error);
  EXPECT_EQ(job.status().state, PrecomputeJob::State::Idle);
  EXPECT_EQ(job.status().run, 0u);
}

}  // namespace
}  // namespace vos
