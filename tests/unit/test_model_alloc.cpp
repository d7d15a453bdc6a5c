// Heap allocations per evaluation: global operator new (and, outside ASan, malloc/calloc/
// realloc) are replaced in this binary and counted around Evaluator::evaluate.
// The replacement operator new below is malloc-based, so free() in delete is the match.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <cstdlib>
#include <new>

#include "dexmon/forecast/crossing.hpp"
#include "dexmon/forecast/descent_rate.hpp"
#include "dexmon/forecast/guidance.hpp"
#include "test_model_common.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define DEXMON_COUNT_MALLOC 0 // ASan owns malloc; operator new is still counted
#else
#define DEXMON_COUNT_MALLOC 1
#endif

namespace {
volatile long g_allocs = 0;
volatile bool g_counting = false;
inline void count()
{
    if (g_counting) g_allocs = g_allocs + 1;
}
} // namespace

#if DEXMON_COUNT_MALLOC
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* malloc(size_t n)
{
    count();
    return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b)
{
    count();
    return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n)
{
    count();
    return __libc_realloc(p, n);
}
#endif

void* operator new(size_t n)
{
    count();
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, std::align_val_t a)
{
    count();
    void* p = nullptr;
    if (posix_memalign(&p, static_cast<size_t>(a), n ? n : 1) != 0) throw std::bad_alloc();
    return p;
}
void* operator new[](size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { std::free(p); }

using namespace dexmon;
using namespace dexmon_test;

namespace {

// The counter sees allocations (positive control), so a 0 below means something.
void test_model_alloc_counter_works(void**)
{
    g_allocs = 0;
    g_counting = true;
    std::string* s = new std::string(100, 'x');
    g_counting = false;
    delete s;
    assert_true(g_allocs >= 1);
}

struct Row {
    const char* oil;
    SpeedMode mode;
    bool temp;
};
Row g_rows[] = {{"hydraulic_22", SpeedMode::limit, false},
                {"synthetic", SpeedMode::measured, true},
                {"none", SpeedMode::limit, false}};

void test_model_alloc_evaluate_is_heap_free(void** state)
{
    const Row& row = *static_cast<Row*>(*state);
    Config cfg = load_config(default_yaml());
    cfg.oil = row.oil;
    cfg.speed_mode = row.mode;
    cfg.oil_temperature.correction = row.temp;
    const ArmModel model = load_arm_model(cfg.urdf_path, cfg);
    Evaluator ev(model, cfg);
    EvalInput in;
    EvalResult r;
    double sum = 0;
    g_allocs = 0;
    g_counting = true;
    for (int i = 0; i < 2000; ++i) {
        in.q_rad = posture(i);
        for (int j = 0; j < 6; ++j) {
            in.qd_rad_s[j] = 0.3 * std::sin(0.37 * i + j);
            in.qdd_rad_s2[j] = 0.8 * std::cos(0.21 * i - j);
        }
        in.pressure_pa = (i % 130 - 5) * 1e6; // -5..124 MPa: clamp and extension too
        in.oil_temp_c = (i % 40) - 2;
        ev.evaluate(in, r);
        sum += r.i_mean_m;
    }
    g_counting = false;
    print_message("# %s: %ld heap allocations in 2000 evaluations (checksum %.6f)\n", row.oil, (long)g_allocs, sum);
    assert_int_equal(g_allocs, 0);
    assert_true(std::isfinite(sum) && sum > 0);
}

// The forecast's calls once constructed: crossings, a rate, the gradient, both suggestions.
void test_model_alloc_forecast_is_heap_free(void**)
{
    Config cfg = load_config(default_yaml());
    const ArmModel model = load_arm_model(cfg.urdf_path, cfg);
    Evaluator ev(model, cfg);
    forecast::PressureHistory h;
    EvalInput in;
    in.q_rad << 0, rad(30), rad(-30), 0, rad(45), 0;
    in.pressure_pa = 30e6;
    const double thr[2] = {0.30, 0.15};
    double sum = 0;
    g_allocs = 0;
    g_counting = true;
    for (int i = 0; i < 600; ++i) h.push(int64_t(100000) * i, 30e6 + 1e3 * i);
    sum += h.rate(forecast::RateParams{}).rate_pa_s;
    sum += forecast::find_crossings(ev, in, thr, 2, forecast::CrossingParams{}).crossing[1].pressure_pa;
    sum += forecast::i_mean_gradient(ev, in, 1e-5).sum();
    sum += forecast::suggest_free(ev, in, forecast::GuidanceParams{}).i_mean_m;
    sum += forecast::suggest_tool_fixed(ev, in, forecast::GuidanceParams{}).i_mean_m;
    g_counting = false;
    print_message("# forecast: %ld heap allocations (checksum %.6g)\n", (long)g_allocs, sum);
    assert_int_equal(g_allocs, 0);
    assert_true(std::isfinite(sum) && sum > 0);
}

} // namespace

int main()
{
    NamedTests t;
    t.add("test_model_alloc_counter_works", test_model_alloc_counter_works);
    for (Row& r : g_rows)
        t.add(std::string("test_model_alloc_evaluate_is_heap_free_") + r.oil, test_model_alloc_evaluate_is_heap_free,
              &r);
    t.add("test_model_alloc_forecast_is_heap_free", test_model_alloc_forecast_is_heap_free);
    return t.run("model_alloc");
}
