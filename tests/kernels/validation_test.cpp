// Bad input to the kernel gives InvalidInput with a message that names the problem.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <vector>

#include "fastfrenet/kernels/errors.hpp"
#include "fastfrenet/kernels/executor.hpp"
#include "fastfrenet/workload/reference_workload.hpp"
#include "test_support.hpp"

namespace ff = fastfrenet;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ff::InvalidInput& e) {
    return e.what();
  }
  return "no error";
}

class KernelValidation : public ::testing::Test {
 protected:
  void SetUp() override {
    w = ff::planner::reference_workload();
    ff::planner::fill_batch(ff::planner::reference_grid(0, w.state, w.sampling), w.state, w.sampling, batch);
  }
  std::string evaluate_error(const ff::kernels::EvaluationSettings& st) {
    return error_of([&] { ff::kernels::evaluate(batch, w.path.view(), st, ff::test::kReference); });
  }
  ff::planner::ReferenceWorkload w;
  ff::soa::TrajectoryBatch batch;
};

TEST_F(KernelValidation, SettingsAreChecked) {
  auto st = w.evaluation;
  st.grid.dt = 0.0;
  EXPECT_NE(evaluate_error(st).find("time step dt"), std::string::npos);
  st = w.evaluation;
  st.grid.points = 1;
  EXPECT_NE(evaluate_error(st).find("number of time points"), std::string::npos);
  st.grid.points = ff::kernels::kMaxPoints + 1;
  EXPECT_NE(evaluate_error(st).find("number of time points"), std::string::npos);
  st = w.evaluation;
  st.limits.a_max = std::nan("");
  EXPECT_NE(evaluate_error(st).find("a_max"), std::string::npos);
  st = w.evaluation;
  st.limits.kappa_dot_max = -1;
  EXPECT_NE(evaluate_error(st).find("kappa_dot_max"), std::string::npos);
  st = w.evaluation;
  st.weights[ff::soa::CostTerm::jerk] = std::numeric_limits<double>::infinity();
  EXPECT_NE(evaluate_error(st).find("cost weight 'jerk'"), std::string::npos);
  st = w.evaluation;
  st.grid.points = 21;  // T = 2.0 s < t1 = 3.0 s of some samples
  EXPECT_NE(evaluate_error(st).find("t1 must be in (0, T = 2]"), std::string::npos);
}

TEST_F(KernelValidation, EmptyBatchAndStateOffThePathAreRejected) {
  ff::soa::TrajectoryBatch empty;
  EXPECT_NE(error_of([&] { ff::kernels::evaluate(empty, w.path.view(), w.evaluation, ff::test::kReference); })
                .find("empty (zero samples)"),
            std::string::npos);
  auto x0 = w.state;
  x0.s = 400.0;  // the path is 300 m long
  ff::planner::fill_batch(ff::planner::reference_grid(0, x0, w.sampling), x0, w.sampling, batch);
  EXPECT_NE(evaluate_error(w.evaluation).find("off the reference path: s0 = 400"), std::string::npos);
  const auto circle = ff::test::circle_path(5.0, 20.0, 0.5);
  x0 = w.state;
  x0.s = 10.0;
  x0.d = 6.0;  // beyond the centre of curvature of a 5 m circle
  ff::planner::fill_batch(ff::planner::reference_grid(0, x0, w.sampling), x0, w.sampling, batch);
  EXPECT_NE(error_of([&] { ff::kernels::evaluate(batch, circle.view(), w.evaluation, ff::test::kReference); })
                .find("beyond the centre of curvature"),
            std::string::npos);
}

TEST_F(KernelValidation, PathSegmentsWithoutCurvatureCoefficientsAreRejected) {
  // A producer of PathSegments that sets theta but not the derived curvature polynomials would get wrong
  // curvatures without an error; the kernel names the step it missed.
  const ff::kernels::ReferencePathView good = w.path.view();
  std::vector<ff::kernels::PathSegment> segments(good.segments.begin(), good.segments.end());
  segments.back().kappa[2] = 0.0;  // as if set_derivative_coefficients had not run
  ff::kernels::ReferencePathView bad = good;
  bad.segments = segments;
  EXPECT_NE(error_of([&] { ff::kernels::evaluate(batch, bad, w.evaluation, ff::test::kReference); })
                .find("set_derivative_coefficients"),
            std::string::npos);
  ff::kernels::set_derivative_coefficients(segments.back());
  EXPECT_EQ(error_of([&] { ff::kernels::evaluate(batch, bad, w.evaluation, ff::test::kReference); }), "no error");
}

TEST_F(KernelValidation, EvaluateStatesRejectsUnknownAndDuplicateSlots) {
  ff::soa::PointStates ps;
  std::vector<std::uint32_t> bad{static_cast<std::uint32_t>(batch.slot_size())};
  EXPECT_NE(error_of([&] {
              ff::kernels::evaluate_states(batch, bad, w.path.view(), w.evaluation, ff::test::kReference, ps);
            }).find("is not a trajectory"),
            std::string::npos);
  std::vector<std::uint32_t> twice{0, 0};
  EXPECT_NE(error_of([&] {
              ff::kernels::evaluate_states(batch, twice, w.path.view(), w.evaluation, ff::test::kReference, ps);
            }).find("requested twice"),
            std::string::npos);
}

TEST_F(KernelValidation, NonFiniteTrajectoriesAreNeverFeasible) {
  batch.lat[0][batch.lateral_slot(0)] = std::numeric_limits<double>::quiet_NaN();  // c3 of slot 0
  ff::kernels::evaluate(batch, w.path.view(), w.evaluation, ff::test::kReference);
  EXPECT_EQ(batch.feasible[0], 0);
  EXPECT_EQ(batch.first_violation[static_cast<std::size_t>(ff::soa::Check::frenet_validity)][0], 0);
}

TEST_F(KernelValidation, UnsupportedIsaIsAnError) {
  // FASTFRENET_ISA caps the ISAs the dispatcher may use, so the error path is testable on any CPU.
  ::setenv("FASTFRENET_ISA", "scalar", 1);
  EXPECT_EQ(ff::kernels::best_isa(), ff::kernels::Isa::scalar);
  const std::string e = error_of([&] {
    ff::kernels::evaluate(batch, w.path.view(), w.evaluation, {ff::kernels::Precision::float32, ff::kernels::Isa::avx2});
  });
  ::unsetenv("FASTFRENET_ISA");
  EXPECT_NE(e.find("backend ISA 'avx2' is not supported"), std::string::npos) << e;
}

}  // namespace

namespace {

TEST(Validation, ExecutorThreadCountsAreBounded) {
  // oneTBB segfaults for 10^5 threads and more: a clear error instead, naming the bound.
  EXPECT_THROW(fastfrenet::kernels::Executor(-1), fastfrenet::InvalidInput);
  try {
    fastfrenet::kernels::Executor too_many(100000);
    ADD_FAILURE() << "100000 threads must be refused";
  } catch (const fastfrenet::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("at most 4096 threads"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fastfrenet::kernels::Executor(3).threads(), 3);
}

}  // namespace
