// Heap allocations of the per-sample loops: they must not grow with the number of output samples.
//
// A heap temporary per sample costs little on one thread, but sweep workers then contend on the
// allocator (measured: 1.63× instead of 1.90× on 2 cores, issue 5). This test counts calls to
// malloc/calloc/realloc (glibc, interposed below) for a short and a long run of each solver and of
// the post-processing, and requires the difference to stay O(1): a sample loop that allocates
// would add one or more allocations per sample, here ≥ 35 000.
//
// Only where the interposition is possible: glibc without a sanitizer (a sanitizer runtime owns
// malloc). Elsewhere the tests are skipped.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include "geardyn/coordinates.hpp"
#include "geardyn/cvode_solver.hpp"
#include "geardyn/exact_solver.hpp"
#include "geardyn/modal_solver.hpp"
#include "geardyn/model_file.hpp"
#include "geardyn/response.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define GEARDYN_NO_MALLOC_HOOK 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GEARDYN_NO_MALLOC_HOOK 1
#endif
#if defined(__GLIBC__) && !defined(GEARDYN_NO_MALLOC_HOOK)
#define GEARDYN_COUNT_ALLOCS 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#if GEARDYN_COUNT_ALLOCS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace geardyn {
namespace {

const std::string kData = GEARDYN_DATA_DIR;
// Samples: t_end 0.5 s → 5 001, t_end 4 s → 40 001 (dt 0.1 ms); the bundled model's first load
// breakpoint (2 s) falls inside the long run only, which adds a few allocations of its own.
constexpr double kShort = 0.5, kLong = 4.0;
constexpr long kAllowedGrowth = 64;  // vectors that double, a segment more; far below 35 000

template <class F>
long allocations_of(F&& f) {
  const long before = g_allocations.load();
  f();
  return g_allocations.load() - before;
}

class Allocations : public ::testing::Test {
 protected:
  void SetUp() override {
#if !GEARDYN_COUNT_ALLOCS
    GTEST_SKIP() << "malloc cannot be interposed here (not glibc, or a sanitizer owns it)";
#endif
    m = load_model_file(kData + "/paper2022.toml");
    co = Coordinates::from_model(m);
    // The hook itself must see allocations, or every comparison below is vacuous.
    ASSERT_GT(allocations_of([] { Eigen::VectorXd v(1000); v.setZero(); }), 0);
  }
  Model m;
  Coordinates co;
};

TEST_F(Allocations, ExactSolverSampleLoopDoesNotAllocate) {
  for (bool peaks : {false, true}) {
    auto run = [&](double t_end) {
      ExactOptions o = ExactOptions::from_settings(m.simulation);
      o.t_end = t_end;
      o.locate_peaks = peaks;  // located extrema go to Response::extra_loads, stored flat
      return allocations_of([&] { (void)solve_exact(m, co, o); });
    };
    const long a = run(kShort), b = run(kLong);
    EXPECT_LE(b - a, kAllowedGrowth) << "locate_peaks " << peaks << ": short " << a << ", long " << b;
  }
}

TEST_F(Allocations, CvodeStepLoopDoesNotAllocatePerStep) {
  // ~60 000 steps for 0.5 s, ~230 000 for 4 s, each one an extra sample (record_steps).
  CvodeWorkspace ws;
  auto run = [&](double t_end) {
    CvodeOptions o = CvodeOptions::from_settings(m.simulation);
    o.t_end = t_end;
    Response r;
    const long n = allocations_of([&] { r = solve_cvode(m, co, o, ws); });
    EXPECT_GT(r.extra_t.size(), static_cast<std::size_t>(5000 * t_end)) << "the run must record its steps";
    return n;
  };
  const long a = run(kShort), b = run(kLong);
  EXPECT_LE(b - a, kAllowedGrowth) << "short " << a << ", long " << b;
}

TEST_F(Allocations, ModalSolverSampleLoopDoesNotAllocate) {
  for (std::size_t modes : {std::size_t{0}, std::size_t{2}}) {  // all modes; truncated with static correction
    auto run = [&](double t_end) {
      ModalOptions o = ModalOptions::from_settings(m.simulation);
      o.t_end = t_end;
      o.modes = modes;
      return allocations_of([&] { (void)solve_modal(m, co, o); });
    };
    const long a = run(kShort), b = run(kLong);
    EXPECT_LE(b - a, kAllowedGrowth) << "modes " << modes << ": short " << a << ", long " << b;
  }
}

TEST_F(Allocations, SummaryAndComparisonDoNotAllocatePerSample) {
  auto responses = [&](double t_end) {
    ExactOptions e = ExactOptions::from_settings(m.simulation);
    e.t_end = t_end;
    ModalOptions mo = ModalOptions::from_settings(m.simulation);
    mo.t_end = t_end;
    return std::make_pair(solve_exact(m, co, e), solve_modal(m, co, mo));
  };
  const auto s = responses(kShort), l = responses(kLong);
  const long sum_short = allocations_of([&] { (void)summarize(m, co, s.first); });
  const long sum_long = allocations_of([&] { (void)summarize(m, co, l.first); });
  EXPECT_LE(sum_long - sum_short, kAllowedGrowth) << "summarize: short " << sum_short << ", long " << sum_long;
  const long cmp_short = allocations_of([&] { (void)compare_responses(s.second, s.first); });
  const long cmp_long = allocations_of([&] { (void)compare_responses(l.second, l.first); });
  EXPECT_LE(cmp_long - cmp_short, kAllowedGrowth) << "compare: short " << cmp_short << ", long " << cmp_long;
}

}  // namespace
}  // namespace geardyn
